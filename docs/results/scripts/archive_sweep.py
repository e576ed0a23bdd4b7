#!/usr/bin/env python3
"""Copy the complete and failed runs of a sweep folder into a small folder that can be committed.

    archive_sweep.py SWEEP_DIR ARCHIVE_DIR

The archive is itself a sweep folder. Copied back under a new sweep's --out, it makes
`rbcflow sweep` skip every variation it holds (their diagnostics.h5 say "complete" for the same
scene), and `rbcflow report ARCHIVE_DIR` reads it. It keeps sweep.json, each replica set's
ensemble.h5, and for each complete or failed run its diagnostics.h5 and scene.resolved.toml:
about 0.2 MB a run instead of 30-60 MB (a failed run's last_good.h5 stays out too; the report
reads its scene and cause). Frames and checkpoints stay out. A run is deterministic, so
`rbcflow run RUN/scene.resolved.toml --out RUN --overwrite` rebuilds its frames bit for bit,
should the report's snapshot strip need them. Runs already in the archive are kept. Without
checkpoints, a study that later runs longer starts its archived runs again (a sweep extends a
run from its final checkpoint.h5).
"""
import json
import os
import shutil
import sys
from pathlib import Path


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    src, dst = Path(sys.argv[1]), Path(sys.argv[2])
    sweep = json.loads((src / "sweep.json").read_text())
    dst.mkdir(parents=True, exist_ok=True)
    copied = 0
    for v in sweep["variations"]:
        run = src / v["dir"]
        # A shared variation's folder is a relative link to the first one's: the same link here.
        if run.is_symlink():
            link = dst / v["dir"]
            if link.is_dir() and not link.is_symlink():
                shutil.rmtree(link)  # a run of its own once, shared now
            if not link.is_symlink():
                link.parent.mkdir(parents=True, exist_ok=True)
                link.symlink_to(os.readlink(run), target_is_directory=True)
            continue
        if v.get("status") not in ("complete", "failed") or "same_as" in v:
            continue
        out = dst / v["dir"]
        # A run shared through a link once, its own now (a study that runs longer): the link
        # goes, so that the copy does not land in the other study's run.
        if out.is_symlink():
            out.unlink()
        out.mkdir(parents=True, exist_ok=True)
        for name in ("diagnostics.h5", "scene.resolved.toml"):
            shutil.copy2(run / name, out / name)
        ensemble = run.parent / "ensemble.h5"
        if "replica" in v and ensemble.exists():
            shutil.copy2(ensemble, out.parent / "ensemble.h5")
        copied += 1
    # The sweep's record, with the runs' statuses as they were when archived.
    shutil.copy2(src / "sweep.json", dst / "sweep.json")
    print(f"{dst}: {copied} complete or failed runs of {len(sweep['variations'])} variations",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
