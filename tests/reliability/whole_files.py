#!/usr/bin/python3
"""Checks that output files are whole (issue 18: faults and signals while writing them).

    whole_files.py FILE...   prints one line per file, "ok KIND DETAIL" or "broken KIND WHY";
                             exit 0 when every file is whole, 1 otherwise.

PNG: signature, every chunk's CRC, IHDR first and IEND last, and the IDAT stream inflating to
exactly height rows of the declared width (a truncated or torn file fails one of them).
MP4: ffprobe decodes every frame without an error. CSV: every line ends with a newline and has
the header's number of fields. JSON: parses. Anything else: refused (the caller says what to check).
"""
import csv
import json
import struct
import subprocess
import sys
import zlib


class Broken(Exception):
    """The reason a file is not whole."""


CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


def check_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise Broken("no PNG signature")
    at, chunks, idat = 8, [], b""
    width = height = bits = colour = None
    while at < len(data):
        if at + 8 > len(data):
            raise Broken("cut inside a chunk header at byte %d" % at)
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        crc = data[at + 8 + length:at + 12 + length]
        if len(body) != length or len(crc) != 4:
            raise Broken("chunk %r cut at byte %d" % (kind, len(data)))
        if zlib.crc32(kind + body) != struct.unpack(">I", crc)[0]:
            raise Broken("chunk %r fails its CRC" % kind)
        chunks.append(kind)
        if kind == b"IHDR":
            width, height, bits, colour = struct.unpack(">IIBB", body[:10])
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    if not chunks or chunks[0] != b"IHDR" or chunks[-1] != b"IEND":
        raise Broken("no IHDR first or no IEND last")
    row = 1 + (width * CHANNELS[colour] * bits + 7) // 8
    try:
        pixels = zlib.decompress(idat)
    except zlib.error as error:
        raise Broken("IDAT does not inflate: %s" % error)
    if len(pixels) != row * height:
        raise Broken("IDAT holds %d bytes, %d x %d needs %d" % (len(pixels), width, height, row * height))
    return "%dx%d" % (width, height)


def check_mp4(path):
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                            "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", path],
                           capture_output=True, text=True)
    if probe.returncode != 0 or probe.stderr.strip() or not probe.stdout.strip().isdigit():
        raise Broken("ffprobe: " + (probe.stderr.strip() or probe.stdout.strip() or "no frames"))
    return "%s frames" % probe.stdout.strip()


def check_csv(path):
    text = open(path, newline="").read()
    if not text.endswith("\n"):
        raise Broken("the last line has no newline (a torn row)")
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise Broken("empty")
    for number, fields in enumerate(rows[1:], 2):
        if len(fields) != len(rows[0]):
            raise Broken("line %d has %d fields, the header %d" % (number, len(fields), len(rows[0])))
    return "%d rows" % (len(rows) - 1)


def check_json(path):
    try:
        json.load(open(path))
    except ValueError as error:
        raise Broken("JSON: %s" % error)
    return "parses"


CHECKS = {".png": check_png, ".mp4": check_mp4, ".csv": check_csv, ".json": check_json}


def main(paths):
    broken = 0
    for path in paths:
        kind = path[path.rfind(".") + 1:]
        try:
            if "." + kind not in CHECKS:
                raise Broken("no check for this kind of file")
            print("ok", kind, path, CHECKS["." + kind](path))
        except (Broken, OSError) as why:
            print("broken", kind, path, why)
            broken += 1
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
