"""``python -m actgen``: the CLI. A Ctrl-C while the CLI is still being imported (a third of a
second, longer on a loaded machine) ends it as one inside a command does: one line, exit 130."""

try:
    from actgen.cli import entry
except KeyboardInterrupt:
    import sys

    print("actgen: interrupted", file=sys.stderr)
    exec("")  # clears CPython's "unhandled interrupt" mark: see actgen.cli._forget_unhandled_interrupt
    raise SystemExit(130) from None

entry()
