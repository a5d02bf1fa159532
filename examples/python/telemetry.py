#!/usr/bin/env python3
"""Read a rig's vehicle state from Python, through the JSON mirror (`rigsim node mirror`).

The mirror republishes the rig's telemetry decoded, as one JSON object per message, on
`rigsim/<rig>/json/<topic>`:

    {"topic": "vehicle/state", "type": "rigsim.VehicleState",
     "header": {"seq": 12, "tick": 2400, "sim_time_ns": ..., "sent_mono_ns": ...},
     "msg": {"speed_mps": 30.0, "gear": 4, "engine_rpm": 6000.0, "lap_distance_m": ..., ...}}

so this script needs only the `eclipse-zenoh` package and the standard library: no decoder of
rigsim's binary envelope. It prints one line per message and exits 0 after `--count` messages,
or 1 with the reason (no connection, nothing within `--timeout`, a message that is not the
mirror's JSON).

    python3 telemetry.py --connect tcp/127.0.0.1:7447 --rig desk --count 10
    python3 telemetry.py --config alice/alice.json5 --rig room      # an engineer, over TLS
"""

import argparse
import json
import os
import queue
import sys
import time

try:
    import zenoh
except ImportError:
    sys.exit(
        "telemetry.py: the Python package `zenoh` is missing: "
        "python3 -m pip install eclipse-zenoh==1.10.2"
    )


def parse_args(argv):
    p = argparse.ArgumentParser(description="Print a rig's vehicle state from the JSON mirror.")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument(
        "--connect", metavar="ENDPOINT", help="zenoh endpoint of the rig, e.g. tcp/127.0.0.1:7447"
    )
    where.add_argument(
        "--config",
        metavar="FILE",
        help="a zenoh json5 file, e.g. an engineer's (rigsim certs issue --client-config)",
    )
    p.add_argument("--rig", default="desk", help="rig id (default: desk)")
    p.add_argument(
        "--topic", default="vehicle/state", help="mirrored topic (default: vehicle/state)"
    )
    p.add_argument("--count", type=int, default=10, help="exit after this many messages")
    p.add_argument("--timeout", type=float, default=30.0, help="give up after this many seconds")
    a = p.parse_args(argv)
    if a.count < 1:
        p.error(f"--count {a.count}: expected at least 1")
    if not a.timeout > 0:
        p.error(f"--timeout {a.timeout}: expected a positive number of seconds")
    return a


def zenoh_config(a):
    if a.config:
        if not os.path.isfile(a.config):
            raise ValueError(f"--config {a.config}: no such file")
        return zenoh.Config.from_file(a.config)
    # A client: it listens nowhere and needs no scouting; multicast off as everywhere in rigsim.
    c = zenoh.Config()
    c.insert_json5("mode", '"client"')
    c.insert_json5("connect/endpoints", json.dumps([a.connect]))
    c.insert_json5("scouting/multicast/enabled", "false")
    return c


def describe(m):
    """One line of what an engineer looks at, from one mirrored VehicleState."""
    v, h = m["msg"], m["header"]
    return (
        f"{m['topic']} seq={h['seq']} tick={h['tick']} "
        f"speed={v['speed_mps'] * 3.6:.3f} km/h gear={v['gear']} rpm={v['engine_rpm']:.0f} "
        f"lap_distance={v['lap_distance_m']:.3f} m lap={v['lap']}"
    )


def main(argv):
    a = parse_args(argv)
    key = f"rigsim/{a.rig}/json/{a.topic.strip('/')}"
    # zenoh calls the handler on its own thread: hand samples over through a bounded queue and
    # drop when it is full, so a slow terminal never holds zenoh up.
    samples = queue.Queue(maxsize=1000)

    def on_sample(sample):
        try:
            samples.put_nowait(sample.payload.to_bytes())
        except queue.Full:
            pass

    try:
        session = zenoh.open(zenoh_config(a))
    except Exception as e:  # zenoh raises ZError; a bad file raises too
        print(f"telemetry.py: cannot open a zenoh session: {e}", file=sys.stderr)
        return 1
    with session:
        session.declare_subscriber(key, on_sample)
        deadline = time.monotonic() + a.timeout
        got = 0
        while got < a.count:
            left = deadline - time.monotonic()
            if left <= 0:
                print(
                    f"telemetry.py: {got} of {a.count} messages on {key} in {a.timeout} s "
                    "(is `rigsim node mirror` running on that rig?)",
                    file=sys.stderr,
                )
                return 1
            try:
                payload = samples.get(timeout=left)
            except queue.Empty:
                continue
            try:
                m = json.loads(payload)
                line = describe(m) if m["type"] == "rigsim.VehicleState" else json.dumps(m)
            except (ValueError, KeyError, TypeError) as e:
                print(
                    f"telemetry.py: {key}: not the mirror's JSON ({e!r}): {payload[:80]!r}",
                    file=sys.stderr,
                )
                return 1
            print(line, flush=True)
            got += 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
