"""The benchmark by mass knowledge (`make benchmark-masses`, issue 26): one table of every
analyzer under every choice of what it was told, from the rescored folders' summary.json and
witness.json, with the versions that produced them.

    python bench/masses_table.py FOLDER...
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def told(masses: dict) -> str:
    kinds = {"density": f"density {masses.get('density_kg_m3', 0):g} kg/m³",
             "jitter": f"jitter {masses.get('jitter_pct', 0):g} %"}  # fmt: skip
    text = kinds.get(masses["masses"], masses["masses"])
    factor = masses.get("mass_range_factor")
    return text if not factor else f"{text}, range {factor[0]:g}–{factor[1]:g}"


def main(folders: list[str]) -> None:
    rows = ["| told | analyzer | trials | exact fall set | dangerous | over-cautious | verdict "
            "right | µs/call | over-cautious with a witness that drops something |",
            "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    versions = None
    for folder in map(Path, folders):
        summary = json.loads((folder / "summary.json").read_text())
        witness = json.loads((folder / "witness.json").read_text())["analyzers"]
        versions = summary["versions"]
        for name, c in summary["analyzers"].items():
            right = 1 - (c["dangerous"] + c["over_cautious"]) / c["trials"]
            w = witness.get(name)
            seen = f"{w['witness_falls']} of {w['over_cautious']}" if w else "–"
            rows.append(f"| {told(summary['masses'])} | {name} | {c['trials']} | {c['exact']} "
                        f"({100 * c['exact'] / c['trials']:.1f} %) | {c['dangerous']} | "
                        f"{c['over_cautious']} | {100 * right:.1f} % | "
                        f"{c.get('us_per_call', 0):.0f} | {seen} |")  # fmt: skip
    print("\n".join(rows))
    if versions:
        print("versions: " + ", ".join(f"{k} {v}" for k, v in versions.items() if k != "platform"))


if __name__ == "__main__":
    main(sys.argv[1:])
