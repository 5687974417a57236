"""The MuJoCo side: scenes compiled to MJCF, the arm, removals and their outcomes.

Only this package (and vision) imports MuJoCo; the reasoning core never does.
"""
