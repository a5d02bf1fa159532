#!/usr/bin/env python3
"""Independent check of a file written by rigsim-logger, with the PyPI `mcap` reader.

usage: check_mcap.py FILE.mcap EXPECTED.json
       check_mcap.py FILE.mcap -

EXPECTED.json: {"channels": {topic: {"schema": name, "schema_encoding": enc,
                                     "message_encoding": enc, "count": n}}}
A count of -1 means "at least one" (the logger's own periodic stats record).
With "-" instead of EXPECTED.json (a file from a live rig, e.g. `rigsim demo`) every channel in
the file is expected as it is, and every one of its messages is still read and validated.

Checks: the set of channels (topic, schema name, encodings) is exactly the expected one; the
message count per channel matches, both counted while reading and in the summary statistics;
every JSON message parses and validates against its channel's JSON Schema (python-jsonschema,
draft taken from the schema's "$schema"). Prints a line per channel; exits 1 on any mismatch.
"""
import json
import sys

import jsonschema
from mcap.reader import make_reader


def main() -> int:
    path, expected_path = sys.argv[1], sys.argv[2]
    if expected_path == "-":
        expected = None
    else:
        with open(expected_path) as f:
            expected = json.load(f)["channels"]
    errors = []
    counts = {}
    validators = {}
    invalid = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None:
            print("FAIL: no summary section", file=sys.stderr)
            return 1
        channels = {c.topic: c for c in summary.channels.values()}
        if expected is None:
            expected = {}
            for topic, ch in channels.items():
                schema = summary.schemas.get(ch.schema_id)
                expected[topic] = {
                    "schema": schema.name if schema else "",
                    "schema_encoding": schema.encoding if schema else "",
                    "message_encoding": ch.message_encoding,
                    "count": -1,
                }
        for topic, ch in channels.items():
            schema = summary.schemas.get(ch.schema_id)
            exp = expected.get(topic)
            if exp is None:
                errors.append(f"unexpected channel {topic}")
                continue
            got = (schema.name if schema else "", schema.encoding if schema else "", ch.message_encoding)
            want = (exp["schema"], exp["schema_encoding"], exp["message_encoding"])
            if got != want:
                errors.append(f"{topic}: schema/encodings {got}, expected {want}")
            if schema is not None and schema.encoding == "jsonschema":
                doc = json.loads(schema.data)
                cls = jsonschema.validators.validator_for(doc)
                cls.check_schema(doc)
                validators[ch.id] = cls(doc)
        for topic in expected:
            if topic not in channels:
                errors.append(f"missing channel {topic}")
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.message_encoding == "json":
                try:
                    value = json.loads(message.data)
                except ValueError as e:
                    errors.append(f"{channel.topic}: message at log_time {message.log_time} is not JSON: {e}")
                    continue
                v = validators.get(channel.id)
                if v is None:
                    errors.append(f"{channel.topic}: JSON channel without a jsonschema schema")
                    continue
                err = next(iter(v.iter_errors(value)), None)
                if err is not None:
                    invalid[channel.topic] = invalid.get(channel.topic, 0) + 1
                    if invalid[channel.topic] == 1:
                        errors.append(f"{channel.topic}: message at log_time {message.log_time} does not validate: {err.message}")
        stats_counts = {}
        if summary.statistics is not None:
            for cid, n in summary.statistics.channel_message_counts.items():
                stats_counts[summary.channels[cid].topic] = n
    for topic, exp in sorted(expected.items()):
        n = counts.get(topic, 0)
        ok = n >= 1 if exp["count"] == -1 else n == exp["count"]
        if not ok:
            errors.append(f"{topic}: {n} messages read, expected {exp['count']}")
        if stats_counts.get(topic, 0) != n:
            errors.append(f"{topic}: summary statistics say {stats_counts.get(topic, 0)}, read {n}")
        print(f"{topic:45s} {n:8d} messages, {invalid.get(topic, 0)} invalid")
    for e in errors:
        print("FAIL:", e, file=sys.stderr)
    print("OK" if not errors else f"{len(errors)} problems")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
