#!/usr/bin/env python3
"""Decodes every event of an LCM log with the generated Python types (acceptance 2 of issue [D1]).

usage: check_log.py LOG [--require CHANNEL ...] [--whole] [--json OUT]
Every event must decode with the type whose fingerprint it carries (except LCM's own untyped
LCM_SELF_TEST probe, which is listed but not decoded); prints a table of channels, types, counts,
bytes and bytes/s over the log's time span (the bandwidth of each channel); exit 1 when an event does
not decode, a required channel is missing or, with --whole, the file does not end on a whole event.
Needs PYTHONPATH=build/lcmtypes/python and the `lcm` module of the project's .venv.
"""
import argparse
import importlib
import json
import os
import pkgutil
import sys

import lcm


def generated_types():
    """fingerprint -> class, over every type of the packages bot_core and stewart."""
    types = {}
    for pkg_name in ("bot_core", "stewart"):
        pkg = importlib.import_module(pkg_name)
        for info in pkgutil.iter_modules(pkg.__path__):
            mod = importlib.import_module(f"{pkg_name}.{info.name}")
            cls = getattr(mod, info.name)
            types[cls._get_packed_fingerprint()] = cls
    return types


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("log")
    ap.add_argument("--require", nargs="*", default=[])
    ap.add_argument("--whole", action="store_true", help="the file must end on a whole event (nothing torn)")
    ap.add_argument("--json")
    a = ap.parse_args()
    types = generated_types()
    table, size, failures = {}, {}, []
    whole_bytes, t_first, t_last = 0, None, None
    for ev in lcm.EventLog(a.log, "r"):
        n = 28 + len(ev.channel.encode()) + len(ev.data)  # sync, eventnum, timestamp, two lengths; channel; data
        whole_bytes += n
        t_first = ev.timestamp if t_first is None else t_first
        t_last = ev.timestamp
        if ev.channel == "LCM_SELF_TEST":  # LCM's own untyped start-up probe of udpm
            table[(ev.channel, "(lcm self-test)")] = table.get((ev.channel, "(lcm self-test)"), 0) + 1
            size[(ev.channel, "(lcm self-test)")] = size.get((ev.channel, "(lcm self-test)"), 0) + n
            continue
        cls = types.get(ev.data[:8])
        key = (ev.channel, cls.__name__ if cls else "?")
        table[key] = table.get(key, 0) + 1
        size[key] = size.get(key, 0) + n
        if cls is None:
            failures.append(f"{ev.channel}: event {ev.eventnum} has an unknown fingerprint {ev.data[:8].hex()}")
            continue
        try:
            cls.decode(ev.data)
        except Exception as e:  # noqa: BLE001 - every decoding failure is reported
            failures.append(f"{ev.channel}: event {ev.eventnum} does not decode as {cls.__name__}: {e}")
    span_s = max((t_last - t_first) * 1e-6, 1e-6) if t_first is not None else 1e-6
    print(f"{'channel':28s} {'type':22s} {'events':>8s} {'bytes':>13s} {'bytes/s':>12s}")
    for (ch, t), n in sorted(table.items()):
        print(f"{ch:28s} {t:22s} {n:8d} {size[(ch, t)]:13d} {size[(ch, t)] / span_s:12.0f}")
    print(f"span {span_s:.1f} s of log time")
    file_bytes = os.path.getsize(a.log)
    if a.whole and whole_bytes != file_bytes:
        failures.append(f"the log does not end on a whole event: {file_bytes - whole_bytes} bytes after the last "
                        f"whole event (of {file_bytes})")
    seen = {ch for ch, _ in table}
    for ch in a.require:
        if ch not in seen:
            failures.append(f"required channel {ch} is not in the log")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"channels": {f"{ch} {t}": n for (ch, t), n in table.items()},
                       "bytes": {f"{ch} {t}": b for (ch, t), b in size.items()}, "span_s": span_s,
                       "failures": failures}, f, indent=1)
    for f in failures[:20]:
        print("FAIL:", f, file=sys.stderr)
    print(f"{sum(table.values())} events, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
