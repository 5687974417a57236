"""The arm model (MJCF), shipped inside the package as disasm.assets."""
