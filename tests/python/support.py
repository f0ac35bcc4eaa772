"""What the Python tests share: paths from ctest's environment, the quadplan command, PNG
reading (no imaging library on the machine) and the runner's trajectory hash."""

import json
import math
import os
import subprocess
import struct
import tempfile
import zlib

import numpy as np

SOURCE = os.environ.get("QUADPLAN_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("QUADPLAN_BINARY", os.path.join(SOURCE, "build", "bin", "quadplan"))
# Every file a test writes goes under this folder, removed when the interpreter exits.
_SCRATCH = tempfile.TemporaryDirectory(prefix="quadplan-py-")


def scratch():
    """A new empty folder, removed at exit."""
    return tempfile.mkdtemp(dir=_SCRATCH.name)


def data(name):
    return os.path.join(SOURCE, "tests", "data", name)


def scenario(name):
    return os.path.join(SOURCE, "scenarios", name)


def quadplan(*args, check=True):
    """Runs the quadplan command; returns (exit status, stdout, stderr)."""
    p = subprocess.run([BINARY, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"quadplan {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return p.returncode, p.stdout, p.stderr


def run_folder(scenario_path, *args):
    """`quadplan run` into a fresh folder; returns (episodes.jsonl's lines, summary.json)."""
    out = os.path.join(scratch(), "run")
    quadplan("run", scenario_path, "--quiet", "--out", out, *args)
    with open(os.path.join(out, "episodes.jsonl")) as f:
        episodes = [json.loads(line) for line in f]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return episodes, summary


def read_png(path):
    """An 8-bit RGB, non-interlaced PNG (what quadplan writes) as an (H, W, 3) uint8 array."""
    with open(path, "rb") as f:
        blob = f.read()
    assert blob[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, header = 8, b"", None
    while pos < len(blob):
        (length,), kind = struct.unpack(">I", blob[pos:pos + 4]), blob[pos + 4:pos + 8]
        body = blob[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
    width, height, depth, colour, _, _, interlace = header
    assert (depth, colour, interlace) == (8, 2, 0), "only 8-bit RGB, not interlaced"
    raw = zlib.decompress(idat)
    stride = width * 3
    rows = np.zeros((height, stride), np.int32)
    previous = np.zeros(stride, np.int32)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        if kind == 0:
            row = line
        elif kind == 2:
            row = (line + previous) & 0xFF
        else:  # Sub, Average and Paeth depend on the pixel to the left: one byte at a time
            row = np.zeros(stride, np.int32)
            for x in range(stride):
                a = row[x - 3] if x >= 3 else 0
                b = previous[x]
                c = previous[x - 3] if x >= 3 else 0
                if kind == 1:
                    predicted = a
                elif kind == 3:
                    predicted = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    predicted = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[x] = (line[x] + predicted) & 0xFF
        rows[y] = row
        previous = row
    return rows.reshape(height, width, 3).astype(np.uint8)


class TrajectoryHash:
    """The runner's trajectory_hash (tools/runs/runner.cpp): FNV-1a over every value rounded to
    micrometres, rows (time, position, velocity, action) first, then every obstacle centre."""

    def __init__(self):
        self.rows, self.centres = [], []

    def add_row(self, time, position, velocity, action):
        self.rows.extend([time, *position, *velocity, action])

    def add_centres(self, centres):
        self.centres.extend(np.asarray(centres, np.float64).ravel())

    def hex(self):
        h = 0xcbf29ce484222325
        for x in self.rows + self.centres:
            # llround: halves away from zero (Python's round() goes to even).
            v = abs(float(x) * 1e6)
            r = math.floor(v)
            r += 1 if v - r >= 0.5 else 0
            q = (r if x >= 0 else -r) & 0xFFFFFFFFFFFFFFFF
            for _ in range(8):
                h ^= q & 0xFF
                h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
                q >>= 8
        return f"{h:016x}"
