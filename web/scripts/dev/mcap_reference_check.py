#!/usr/bin/env python3
"""Reference check of an emss recording with Python's `mcap` package (the MCAP project's own reader),
independent of the Rust and TypeScript code that wrote it.

Lists every channel with its encoding and schema, counts messages per topic, decodes the Foxglove
JSON messages against what Foxglove expects (PoseInFrame quaternions of unit length, Grid data whose
length is column_count * rows * cell_stride, Log levels 1..5), and checks the chunks are compressed.
Exits non-zero on any problem.

    python3 -m venv /tmp/mcap-venv && /tmp/mcap-venv/bin/pip install mcap zstandard
    /tmp/mcap-venv/bin/python web/scripts/dev/mcap_reference_check.py public/recordings/demo.mcap
"""
import base64
import json
import math
import sys
from collections import Counter

from mcap.reader import make_reader

EXPECTED = {
    "/core/start": ("json", "emss.CoreStart"),
    "/serial/rx": ("emss.serial", ""),
    "/serial/tx": ("emss.serial", ""),
    "/core/tick": ("emss.tick", ""),
    "/core/input": ("json", "emss.CoreInput"),
    "/core/snapshot": ("json", "emss.CoreSnapshot"),
    "/robot/tracked_pose": ("json", "foxglove.PoseInFrame"),
    "/emulator/true_pose": ("json", "foxglove.PoseInFrame"),
    "/log": ("json", "foxglove.Log"),
    "/core/settings": ("json", "emss.Settings"),
    "/maps/exploration": ("json", "foxglove.Grid"),
    "/maps/heat": ("json", "foxglove.Grid"),
    "/maps/blob": ("emss.maps", ""),
}
# The web recorder has no emulator truth; the rest must be there.
OPTIONAL = {"/emulator/true_pose"}


def main(path: str) -> int:
    problems = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {s.id: s for s in summary.schemas.values()}
        print(f"{path}: profile {reader.get_header().profile!r}, library {reader.get_header().library!r}")
        for c in sorted(summary.channels.values(), key=lambda c: c.topic):
            schema = schemas[c.schema_id].name if c.schema_id else ""
            print(f"  {c.topic:24} {c.message_encoding:12} {schema or '(no schema)'}")
            want = EXPECTED.get(c.topic)
            if want is None:
                problems.append(f"unexpected channel {c.topic}")
            elif want != (c.message_encoding, schema):
                problems.append(f"{c.topic}: {c.message_encoding}/{schema}, expected {want}")
            if schema and schemas[c.schema_id].encoding != "jsonschema":
                problems.append(f"{schema}: schema encoding {schemas[c.schema_id].encoding}")
            elif schema:
                json.loads(schemas[c.schema_id].data)
        topics = {c.topic for c in summary.channels.values()}
        for t in set(EXPECTED) - topics - OPTIONAL:
            problems.append(f"missing channel {t}")
        compressions = Counter(ci.compression for ci in summary.chunk_indexes)
        print(f"  chunks: {dict(compressions)}")
        if set(compressions) - {"zstd", "lz4"}:
            problems.append(f"uncompressed chunks: {dict(compressions)}")
        counts = Counter()
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] += 1
            if channel.message_encoding != "json":
                if channel.topic == "/core/tick" and len(message.data) != 16:
                    problems.append(f"tick of {len(message.data)} bytes")
                continue
            v = json.loads(message.data)
            if schema.name == "foxglove.PoseInFrame":
                q = v["pose"]["orientation"]
                if abs(math.hypot(q["x"], q["y"], q["z"], q["w"]) - 1) > 1e-9:
                    problems.append(f"{channel.topic}: quaternion not of unit length")
            elif schema.name == "foxglove.Grid":
                data = base64.b64decode(v["data"])
                if len(data) % v["row_stride"] or v["row_stride"] != v["column_count"] * v["cell_stride"]:
                    problems.append(f"{channel.topic}: {len(data)} bytes do not fill rows of {v['row_stride']}")
            elif schema.name == "foxglove.Log":
                if not 1 <= v["level"] <= 5:
                    problems.append(f"log level {v['level']}")
        for t, n in sorted(counts.items()):
            print(f"  {t:24} {n} messages")
    for p in problems:
        print(f"PROBLEM: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
