"""Reads an X window dump (xwd's format: 24/32-bit TrueColor, the Xvfb screens the rviz test takes) into
rows of (r, g, b) and writes it as a PNG, with the standard library only."""

import struct
import zlib


def read_xwd(path):
    """(width, height, rows): rows[y][x] = (r, g, b)."""
    data = open(path, "rb").read()
    fields = struct.unpack(">25I", data[:100])
    header_size, version = fields[0], fields[1]
    if version != 7:
        raise ValueError(f"{path}: not an X11 window dump (version {version})")
    width, height, byte_order = fields[4], fields[5], fields[7]
    bits_per_pixel, bytes_per_line = fields[11], fields[12]
    masks, ncolors = fields[14:17], fields[19]
    if bits_per_pixel not in (24, 32):
        raise ValueError(f"{path}: {bits_per_pixel} bits per pixel (24 or 32 expected)")
    pixels = data[header_size + 12 * ncolors :]
    step = bits_per_pixel // 8
    order = ">" if byte_order else "<"
    shifts = [(m & -m).bit_length() - 1 for m in masks]
    rows = []
    for y in range(height):
        line = pixels[y * bytes_per_line : y * bytes_per_line + width * step]
        row = []
        for x in range(width):
            chunk = line[x * step : x * step + step]
            v = int.from_bytes(chunk, "big" if order == ">" else "little")
            row.append(tuple((v & m) >> s for m, s in zip(masks, shifts)))
        rows.append(row)
    return width, height, rows


def write_png(path, width, height, rows):
    raw = b"".join(b"\0" + bytes(c for px in row for c in px) for row in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)
