"""Perception: the front camera's render turned into a bitmap of blocks (segment), scored against
the scene (report) and over noise and blur (sweep)."""
