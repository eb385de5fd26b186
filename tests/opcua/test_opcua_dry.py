"""The OPC UA server on the dry cell: browse, start, watch, refuse (an asyncua client on 127.0.0.1)."""

from __future__ import annotations

import asyncio
import json
import math

import pytest
from asyncua import Client, ua
from opcua_helpers import (
    MODELS,
    call_raw,
    child_value,
    ns_of,
    pose,
    program,
    robot_variable,
    run,
    state,
    subscribe,
    wait_state,
    watch_state,
)

pytestmark = pytest.mark.opcua

PICK = (pose(0.4, -0.25, 0.15), pose(0.4, -0.25, 0.031), pose(0.4, -0.25, 0.2))


def test_browse_lists_every_skill_task_and_recipe_as_a_program(dry_server):
    async def scenario():
        async with Client(dry_server.url) as client:
            ns = await ns_of(client)
            names = {}
            for folder in ("Skills", "Tasks", "Recipes"):
                node = await client.nodes.objects.get_child(f"{ns}:{folder}")
                names[folder] = sorted([(await c.read_browse_name()).Name for c in await node.get_children()])
            pick = await program(client, "Skills", "pick")
            type_definition = await pick.read_type_definition()
            start = await pick.get_child("0:Start")
            arguments = await child_value(start, "0:InputArguments")
            methods = sorted([(await m.read_browse_name()).Name for m in await pick.get_methods()])
            scan_args = await child_value(
                await (await program(client, "Skills", "scan")).get_child("0:Start"), "0:InputArguments"
            )
            identification = await child_value(
                await client.nodes.objects.get_child(
                    [f"{ns}:MotionDeviceSystem", f"{ns}:Controllers", f"{ns}:Controller"]
                ),
                f"{ns}:Model",
            )
            return names, type_definition, arguments, methods, scan_args, identification

    names, type_definition, arguments, methods, scan_args, identification = run(scenario())
    assert names["Skills"] == [
        "localize_object",
        "pick",
        "pick_localized",
        "place",
        "place_localized",
        "scan",
        "scan_localized",
    ]
    assert names["Tasks"] == ["assembly"] and names["Recipes"] == [
        "RunRecipe",
        "assembly",
        "assembly_tasks",
        "scan_tracked",
    ]
    assert type_definition == ua.NodeId(ua.ObjectIds.ProgramStateMachineType)
    assert methods == ["Halt", "Reset", "Resume", "Start", "Suspend"]
    assert [a.Name for a in arguments] == ["approach", "grip", "depart"]
    assert all(
        a.DataType == ua.NodeId(ua.ObjectIds.Double) and a.ValueRank == 1 and a.ArrayDimensions == [7]
        for a in arguments
    )
    assert "position in m" in arguments[0].Description.Text and "w first" in arguments[0].Description.Text
    by_name = {a.Name: a for a in scan_args}
    assert by_name["path"].ValueRank == 2 and by_name["path"].ArrayDimensions == [0, 7]
    assert by_name["speed"].DataType == ua.NodeId(ua.ObjectIds.Double) and "m/s" in by_name["speed"].Description.Text
    assert identification == "dry backend"


def test_pick_runs_ready_running_ready_with_its_result_seen_by_a_second_client(dry_server):
    async def scenario():
        async with Client(dry_server.url) as caller, Client(dry_server.url) as watcher:
            seen = await watch_state(watcher, await program(watcher, "Skills", "pick"))
            await seen.until(["Ready"], 5)
            pick = await program(caller, "Skills", "pick")
            await pick.call_method("0:Start", *PICK)
            states = await seen.until(["Running", "Ready"], 10)
            ns = await ns_of(caller)
            return (
                states,
                await child_value(pick, "0:FinalResultData", f"{ns}:ok"),
                json.loads(await child_value(pick, f"{ns}:LastResult")),
                (await child_value(pick, "0:LastTransition")).Text,
                await child_value(pick, "0:CurrentState", "0:Id"),
                await child_value(pick, "0:LastTransition", "0:Number"),
                await (await robot_variable(caller, "TcpPose")).read_value(),
            )

    states, ok, result, transition, state_id, transition_number, tcp = run(scenario())
    assert states[-3:] == ["Ready", "Running", "Ready"]
    assert ok is True and result["status"] == "succeeded" and result["skills"][0]["type"] == "pick"
    assert math.isclose(result["seconds"], result["skills"][0]["seconds"]) and result["seconds"] > 0
    assert transition == "RunningToReady" and state_id == ua.NodeId(ua.ObjectIds.ProgramStateMachineType_Ready)
    assert transition_number == 4  # Part 10: RunningToReady is transition 4
    assert tcp[:3] == [0.4, -0.25, 0.2]  # the dry robot was last sent to the depart pose


BAD_PICKS = {
    "a string for a pose": (pose(0.4, -0.25, 0.15), ua.Variant("above the part"), pose(0.4, -0.25, 0.2)),
    "z out of the workspace": (pose(0.4, -0.25, 0.15), pose(0.4, -0.25, 2.5), pose(0.4, -0.25, 0.2)),
    "six numbers": (
        pose(0.4, -0.25, 0.15),
        ua.Variant([0.4, -0.25, 0.03, 0.0, 1.0, 0.0], ua.VariantType.Double),
        pose(0.4, -0.25, 0.2),
    ),
    "not a unit quaternion": (
        pose(0.4, -0.25, 0.15),
        ua.Variant([0.4, -0.25, 0.03, 0.0, 2.0, 0.0, 0.0], ua.VariantType.Double),
        pose(0.4, -0.25, 0.2),
    ),
    "NaN": (
        pose(0.4, -0.25, 0.15),
        ua.Variant([0.4, float("nan"), 0.03, *[0.0, 1.0, 0.0, 0.0]], ua.VariantType.Double),
        pose(0.4, -0.25, 0.2),
    ),
}


def test_bad_arguments_answer_bad_invalid_argument_and_nothing_moves(dry_server):
    async def scenario():
        async with Client(dry_server.url) as client:
            ns = await ns_of(client)
            pick = await program(client, "Skills", "pick")
            motions, tcp = await robot_variable(client, "MotionCount"), await robot_variable(client, "TcpPose")
            before = (await motions.read_value(), await tcp.read_value())
            answers = {}
            for case, args in BAD_PICKS.items():
                result = await call_raw(client, pick, "Start", *args)
                answers[case] = (
                    result.StatusCode.value,
                    [r.value for r in result.InputArgumentResults],
                    await child_value(pick, f"{ns}:LastMethodMessage"),
                    await state(pick),
                )
            with pytest.raises(ua.uaerrors.BadInvalidArgument):
                await pick.call_method("0:Start", *BAD_PICKS["a string for a pose"])
            return before, (await motions.read_value(), await tcp.read_value()), answers

    before, after, answers = run(scenario())
    assert after == before  # not one motion was sent
    for case, (status, per_argument, message, current) in answers.items():
        assert status == ua.StatusCodes.BadInvalidArgument, case
        assert per_argument[0] == ua.StatusCodes.Good and per_argument[2] == ua.StatusCodes.Good, case
        assert "argument 2 'grip'" in message and current == "Ready", case
    assert answers["a string for a pose"][1][1] == ua.StatusCodes.BadTypeMismatch
    assert answers["z out of the workspace"][1][1] == ua.StatusCodes.BadOutOfRange
    assert "workspace" in answers["z out of the workspace"][2] and "norm" in answers["not a unit quaternion"][2]


def test_methods_outside_their_states_answer_bad_invalid_state(dry_server):
    async def scenario():
        async with Client(dry_server.url) as client:
            ns = await ns_of(client)
            place = await program(client, "Skills", "place")
            refused = {}
            for method in ("Reset", "Suspend", "Resume"):
                refused[method] = (await call_raw(client, place, method)).StatusCode.value
            await place.call_method("0:Halt")  # Ready -> Halted
            halted = await state(place)
            refused["Start when halted"] = (await call_raw(client, place, "Start", *PICK)).StatusCode.value
            message = await child_value(place, f"{ns}:LastMethodMessage")
            await place.call_method("0:Reset")
            return refused, halted, message, await state(place), (await child_value(place, "0:LastTransition")).Text

    refused, halted, message, after_reset, transition = run(scenario())
    assert set(refused.values()) == {ua.StatusCodes.BadInvalidState}
    assert halted == "Halted" and "the program is Halted" in message
    assert after_reset == "Ready" and transition == "HaltedToReady"


def test_a_failed_skill_ends_halted_with_its_reason(dry_server):
    """localize_object without a nominal pose finds nothing: found = false fails the skill."""
    recipe = json.loads((MODELS / "recipes" / "assembly.json").read_text(encoding="utf-8"))
    features = dict(recipe["skills"][0]["parameters"]["features"])
    del features["nominal_pose"]
    features = json.dumps(features)

    async def scenario():
        async with Client(dry_server.url) as client:
            ns = await ns_of(client)
            localize = await program(client, "Skills", "localize_object")
            arguments = await child_value(await localize.get_child("0:Start"), "0:InputArguments")
            await localize.call_method("0:Start", ua.Variant(features, ua.VariantType.String))  # camera: its default
            final = await wait_state(localize, "Halted", 10)
            result = json.loads(await child_value(localize, f"{ns}:LastResult"))
            found = await child_value(localize, "0:FinalResultData", f"{ns}:found")
            await localize.call_method("0:Reset")
            return final, result, found, [a.Name for a in arguments]

    final, result, found, names = run(scenario())
    assert names == ["features", "camera"]
    assert final == "Halted" and found is False
    assert result["status"] == "failed" and "found" in result["message"]


def test_a_recipe_program_runs_every_skill_of_the_recipe(dry_server):
    async def scenario():
        async with Client(dry_server.url) as client:
            ns = await ns_of(client)
            recipe = await program(client, "Recipes", "assembly")
            seen = await watch_state(client, recipe)
            await recipe.call_method("0:Start")
            states = await seen.until(["Running", "Ready"], 20)
            return states, json.loads(await child_value(recipe, f"{ns}:LastResult"))

    states, result = run(scenario())
    assert states[-2:] == ["Running", "Ready"]
    assert result["status"] == "succeeded"
    recipe = json.loads((MODELS / "recipes" / "assembly.json").read_text(encoding="utf-8"))
    assert [s["type"] for s in result["skills"]] == [
        s["type"] for s in sorted(recipe["skills"], key=lambda s: s["order"])
    ]
    assert all(s["status"] == "succeeded" for s in result["skills"]) and len(result["skills"]) >= 2


def test_run_recipe_takes_a_checked_recipe_as_json(dry_server):
    recipe = json.loads((MODELS / "recipes" / "scan_tracked.json").read_text(encoding="utf-8"))
    broken = json.loads(json.dumps(recipe))
    broken["skills"][0]["type"] = "scan_sideways"

    async def scenario():
        async with Client(dry_server.url) as client:
            ns = await ns_of(client)
            runner = await program(client, "Recipes", "RunRecipe")
            motions = await robot_variable(client, "MotionCount")
            before = await motions.read_value()
            refused = {}
            for case, text in {"not JSON": "{", "unknown skill": json.dumps(broken)}.items():
                result = await call_raw(client, runner, "Start", ua.Variant(text, ua.VariantType.String))
                refused[case] = (result.StatusCode.value, await child_value(runner, f"{ns}:LastMethodMessage"))
            unmoved = await motions.read_value() == before
            await runner.call_method("0:Start", ua.Variant(json.dumps(recipe), ua.VariantType.String))
            final = await wait_state(runner, "Ready", 20)
            return (
                refused,
                unmoved,
                final,
                json.loads(await child_value(runner, f"{ns}:LastResult")),
                await motions.read_value() - before,
            )

    refused, unmoved, final, result, motions = run(scenario())
    assert all(status == ua.StatusCodes.BadInvalidArgument for status, _ in refused.values()) and unmoved
    assert "not JSON" in refused["not JSON"][1] and "scan_sideways" in refused["unknown skill"][1]
    assert final == "Ready" and result["status"] == "succeeded"
    assert [s["type"] for s in result["skills"]] == [s["type"] for s in recipe["skills"]] and motions > 0


def test_a_task_program_runs_the_task_activity_with_its_arguments(dry_server):
    recipe = json.loads((MODELS / "recipes" / "assembly.json").read_text(encoding="utf-8"))
    features = json.dumps(recipe["skills"][0]["parameters"]["features"])
    values = {
        "wait_pose": pose(0.3, 0.0, 0.5),
        "block_features": ua.Variant(features, ua.VariantType.String),
        "grip_approach": pose(0.0, 0.0, 0.08),
        "grip": pose(0.0, 0.0, 0.015),
        "grip_depart": pose(0.0, 0.0, 0.1),
    }
    for n in (1, 2, 3):
        y = 0.2 + 0.05 * n
        values.update(
            {
                f"slot{n}_approach": pose(0.6, y, 0.15),
                f"slot{n}": pose(0.6, y, 0.061),
                f"slot{n}_depart": pose(0.6, y, 0.2),
            }
        )

    async def scenario():
        async with Client(dry_server.url) as client:
            ns = await ns_of(client)
            task = await program(client, "Tasks", "assembly")
            arguments = await child_value(await task.get_child("0:Start"), "0:InputArguments")
            motions = await robot_variable(client, "MotionCount")
            before = await motions.read_value()
            await task.call_method("0:Start", *[values[a.Name] for a in arguments])
            final = await wait_state(task, "Ready", 20)
            return (
                final,
                await child_value(task, "0:FinalResultData", f"{ns}:ok"),
                await motions.read_value() - before,
                await (await robot_variable(client, "TcpPose")).read_value(),
            )

    final, ok, motions, tcp = run(scenario())
    assert final == "Ready" and ok is True
    assert motions >= 12  # three picks and three places, each several motions
    assert tcp[:3] == pytest.approx([0.6, 0.35, 0.2])  # the last place departs above slot 3


def test_transitions_are_announced_as_program_transition_events(dry_server):
    class Events:
        def __init__(self):
            self.seen = []

        def event_notification(self, event):
            self.seen.append((event.Transition.Text, event.FromState.Text, event.ToState.Text, event.SourceName))

    async def scenario():
        async with Client(dry_server.url) as client:
            place = await program(client, "Skills", "place")
            if await state(place) == "Halted":
                await place.call_method("0:Reset")
            handler = Events()
            subscription = await subscribe(client, handler)
            event_type = client.get_node(ua.ObjectIds.ProgramTransitionEventType)
            await subscription.subscribe_events(place, event_type)
            await place.call_method("0:Start", pose(0.6, 0.25, 0.15), pose(0.6, 0.25, 0.061), pose(0.6, 0.25, 0.2))
            await wait_state(place, "Ready", 10)
            for _ in range(100):
                if len(handler.seen) >= 2:
                    break
                await asyncio.sleep(0.02)
            return handler.seen

    seen = run(scenario())
    assert [s[:3] for s in seen[-2:]] == [
        ("ReadyToRunning", "Ready", "Running"),
        ("RunningToReady", "Running", "Ready"),
    ]
    assert all(s[3] == "place" for s in seen)
