"""Command-line conventions shared by the ridesense Python scripts (scripts/*.py).

    sys.path.insert(0, str(Path(__file__).resolve().parent / "lib"))
    import cli

Exit statuses, as for the C++ tools (docs/architecture.md "Exit codes"): 0 done, 2 a bad or
missing argument or a bad input file (reported before anything is written), 1 a failed write.
Standard library only, so that it imports under any Python (the scripts say in one line when
numpy, h5py or matplotlib is missing).
"""

import argparse
import sys

EXIT_BAD_INPUT = 2    # a bad or missing argument, an input file that cannot be used
EXIT_WRITE_FAILED = 1  # an output that cannot be written


class ArgumentParser(argparse.ArgumentParser):
    """argparse with a one-line usage error: `<tool>: <message> (see --help)`, exit 2.

    argparse's own error() prints the usage block (several lines) and then
    `<prog>: error: <message>`; its messages already name the flag and the value
    ("argument --duration: invalid float value: 'x'").
    """

    def __init__(self, *args, tool, **kwargs):
        super().__init__(*args, **kwargs)
        self.tool = tool

    def error(self, message):
        one_line = " ".join(str(message).split())
        sys.stderr.write(f"{self.tool}: {one_line} (see --help)\n")
        sys.exit(EXIT_BAD_INPUT)


def fail(tool, path, message, status=EXIT_BAD_INPUT):
    """Print `<tool>: <path>: <message>` on stderr (one line); return the exit status."""
    one_line = " ".join(str(message).split())
    print(f"{tool}: {path}: {one_line}", file=sys.stderr)
    return status
