"""The ``tdsuspension`` console script: import the command line, then run it.

Most of a short command's first second is the import of the ``tdsuspension`` package
(numpy, scipy, the models). This module lies outside the package, and imports nothing
before its ``try``, so that Ctrl-C during that import ends as it does later:
``tdsuspension: interrupted`` on stderr, exit code 130, no traceback. (Before this
module runs, Ctrl-C is the interpreter's: during its own start it is killed by the
signal, or reports the interrupted ``site`` import.)
"""


def main() -> int:
    """Run ``tdsuspension.cli.main`` on the command line; its exit code (130 when
    interrupted, also while importing)."""
    try:
        import signal

        interrupted = []

        def on_interrupt(signum, frame):
            interrupted.append(signum)
            raise KeyboardInterrupt

        # an extension module's import can turn the KeyboardInterrupt into another error
        # (numpy: "PyCapsule_Import could not import module"): the record says it was Ctrl-C
        previous = signal.signal(signal.SIGINT, on_interrupt)
        try:
            from tdsuspension.cli import main as run
        except Exception:
            if interrupted:
                raise KeyboardInterrupt from None
            raise
        finally:
            signal.signal(signal.SIGINT, previous)
        return run()
    except KeyboardInterrupt:
        import sys

        sys.stderr.write("tdsuspension: interrupted\n")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
