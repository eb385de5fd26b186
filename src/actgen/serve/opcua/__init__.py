"""``actgen serve opcua``: the skill library as an OPC UA server of Part 10 Programs.

asyncua has the standard node set (``ProgramStateMachineType`` and its states and transitions)
but no behaviour for it; ``machine`` holds the state machine, ``program`` binds one Program
object to it, ``cellside`` runs skills on a runtime backend in a worker thread, ``security``
decides who may connect. ``server.OpcuaService`` ties them together. See docs/opcua.md.
"""

from actgen.serve.opcua.server import OpcuaService, ServeOptions

__all__ = ["OpcuaService", "ServeOptions"]
