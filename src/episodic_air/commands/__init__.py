"""The commands of ``episodic-air``, one thin module each over a library function.

Each module has ``add_parser(subparsers)``, which declares the command's options and their help, and
``run(args) -> int``, which checks the options, calls the library and prints the outcome. Importing
a command module loads only the standard library (argparse): the library behind it (numba, MuJoCo,
matplotlib, ...) is imported inside ``run``, so that ``--help`` and argument errors answer at once.
"""

__all__: list[str] = []
