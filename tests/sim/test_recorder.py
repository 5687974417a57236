"""The log's /tf messages, written out directly, are the bytes json.dumps makes of their dicts."""

from __future__ import annotations

import json

import numpy as np

from disasm.sim.log import stamp
from disasm.sim.recorder import _xyz, _xyzw, tf_json


def test_tf_messages_are_byte_for_byte_what_json_makes_of_them():
    rng = np.random.default_rng(1)
    names = ["block/b1", "arm/link3", 'block/a"quote', "block/ü"]
    for k in range(300):
        n = int(rng.integers(1, 20))
        chosen = [names[i] for i in rng.integers(0, len(names), n)]
        pos = rng.normal(size=(n, 3)) * 10.0 ** float(rng.integers(-12, 4))
        quat = rng.normal(size=(n, 4))
        pos[0, 1] = -0.0 if k % 5 == 0 else pos[0, 1]
        t = float(rng.uniform(0, 100))
        message = {"transforms": [
            {"timestamp": stamp(t), "parent_frame_id": "world", "child_frame_id": name,
             "translation": _xyz(p), "rotation": _xyzw(q)}
            for name, p, q in zip(chosen, pos, quat, strict=True)
        ]}  # fmt: skip
        expected = json.dumps(message, separators=(",", ":")).encode()
        assert tf_json(t, chosen, pos.tolist(), quat.tolist()) == expected
