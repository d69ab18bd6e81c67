#!/usr/bin/env python3
"""exr_values.py FILE [CHANNEL...]: the smallest and largest value and the count of non-finite ones
over the channels (default R G B) of a single-part scanline OpenEXR file, uncompressed or ZIP/ZIPS
(what nytr-render writes with film.effect_channels, and nytr-effect): "min MIN max MAX nonfinite N".
Exit 2 for a file of another kind."""
import math
import struct
import sys
import zlib


def read_header(data):
    """The header of a single-part scanline OpenEXR file's bytes: (offset of the line offset table,
    [(channel name, pixel type)] in stored (name) order, data window (x0, y0, x1, y1), compression)."""
    pos, channels, box, compression = 8, [], None, None
    while data[pos] != 0:
        name_end = data.index(0, pos)
        name = data[pos:name_end].decode()
        type_end = data.index(0, name_end + 1)
        typ = data[name_end + 1:type_end].decode()
        size = struct.unpack_from("<i", data, type_end + 1)[0]
        value = data[type_end + 5:type_end + 5 + size]
        if typ == "chlist":
            p = 0
            while value[p] != 0:
                e = value.index(0, p)
                channels.append((value[p:e].decode(), struct.unpack_from("<i", value, e + 1)[0]))
                p = e + 17
        elif name == "dataWindow":
            box = struct.unpack_from("<4i", value)
        elif name == "compression":
            compression = value[0]
        pos = type_end + 5 + size
    return pos + 1, channels, box, compression


def main():
    path, wanted = sys.argv[1], sys.argv[2:] or ["R", "G", "B"]
    data = open(path, "rb").read()
    if struct.unpack_from("<I", data, 0)[0] != 20000630 or data[5] & 0x1E:
        sys.exit("%s: not a single-part scanline OpenEXR file" % path)
    pos, channels, box, compression = read_header(data)
    lines = {0: 1, 2: 1, 3: 16}.get(compression)  # none, ZIPS, ZIP
    if lines is None:
        print("%s: compression %d is not read here" % (path, compression), file=sys.stderr)
        sys.exit(2)
    width, height = box[2] - box[0] + 1, box[3] - box[1] + 1
    line_bytes = sum(width * (2 if t == 1 else 4) for _, t in channels)
    lo, hi, bad = math.inf, -math.inf, 0
    for chunk in range((height + lines - 1) // lines):
        at = struct.unpack_from("<Q", data, pos + 8 * chunk)[0]
        size = struct.unpack_from("<i", data, at + 4)[0]
        block = data[at + 8:at + 8 + size]
        n = min(lines, height - chunk * lines)
        if compression != 0 and size < n * line_bytes:  # deflated, delta-coded, bytes split in halves
            t = bytearray(zlib.decompress(block))
            for i in range(1, len(t)):
                t[i] = (t[i - 1] + t[i] - 128) & 0xFF
            half = (len(t) + 1) // 2
            block = bytearray(len(t))
            block[0::2], block[1::2] = t[:half], t[half:]
        offset = 0
        for _ in range(n):
            for name, pixel_type in channels:  # stored in name order
                if name in wanted:
                    fmt = "<%d%s" % (width, "e" if pixel_type == 1 else "f" if pixel_type == 2 else "I")
                    for v in struct.unpack_from(fmt, block, offset):
                        if math.isfinite(v):
                            lo, hi = min(lo, v), max(hi, v)
                        else:
                            bad += 1
                offset += width * (2 if pixel_type == 1 else 4)
    print("min %g max %g nonfinite %d" % (lo, hi, bad))


if __name__ == "__main__":
    main()
