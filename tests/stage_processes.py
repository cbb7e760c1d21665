"""The supervisor's stage processes, found through /proc: shared by
test_chaos.py and scripts/chaos_figures.py, which SIGKILL them."""

from __future__ import annotations

from pathlib import Path

STAGES = ["master", "link", "slave", "record"]


def stage_pids(supervisor: int) -> dict[str, int]:
    """The supervisor's children by stage subcommand."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            args = (entry / "cmdline").read_bytes().split(b"\0")
        except (OSError, IndexError, ValueError):
            continue
        if ppid != supervisor:
            continue
        names = [a.decode() for a in args if a]
        for stage in STAGES:
            if stage in names[1:]:
                out[stage] = int(entry.name)
    return out
