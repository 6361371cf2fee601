#!/usr/bin/python3
"""Per-column checksums of a recording.csv: one line "COLUMN FNV1A64" per column.

The hash is FNV-1a 64 over the column's text fields exactly as written in the
file, joined by '\n'. tests/data/paper_recording_columns.txt holds the
checksums of deployment/paper.yaml's recording as it was before the runtime
refactoring (issue 8), re-baselined once for the plant's stage cosines
(issue 12); tests/recording_checksum_test.cc recomputes them.

Usage: scripts/column_checksums.py RECORDING.csv > checksums.txt
"""
import sys

FNV_OFFSET = 0xcbf29ce484222325
FNV_PRIME = 0x100000001b3
MASK = (1 << 64) - 1


def fnv1a64(data: bytes, h: int = FNV_OFFSET) -> int:
    for b in data:
        h ^= b
        h = (h * FNV_PRIME) & MASK
    return h


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    with open(sys.argv[1], "rb") as f:
        header = f.readline().rstrip(b"\n").split(b",")
        columns = [[] for _ in header]
        for line in f:
            fields = line.rstrip(b"\n").split(b",")
            if len(fields) != len(header):
                sys.exit("row with %d fields, header has %d" % (len(fields), len(header)))
            for c, v in zip(columns, fields):
                c.append(v)
    for name, values in zip(header, columns):
        print("%s %016x" % (name.decode(), fnv1a64(b"\n".join(values))))


if __name__ == "__main__":
    main()
