"""disasm: which blocks of a pile can be pulled out without a collapse.

The reasoning core (scene, bitmap, relations, reasoning, planning) imports neither MuJoCo nor
OpenCV; simulation and perception live beside it.
"""

__version__ = "0.1.0"
