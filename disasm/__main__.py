"""`python -m disasm` runs the command line."""

from .cli import main

main()
