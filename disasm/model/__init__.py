"""The model of a pile: what a scene is (`scene`: frozen blocks, validated), how it is read from
and written to YAML (`scene_file`, `scene_write`), its bitmap (`bitmap`: the paper's 2D raster)
and the relations the analyzers reason on (`relations`: lies_on, pivots, borders, mass centres),
computed from the boxes (`geometry`; `contacts` for a pile several rows deep, with `support`,
the geometric questions QS asks, on a line or on the ground plane).

Pure: numpy and yaml, no MuJoCo, OpenCV or CLI.
"""
