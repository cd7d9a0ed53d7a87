"""Checks the files of `gnssray skyplot` as their readers would: the SVG parses as XML with an
<svg> root of the expected size and an embedded raster image; the PNG has its signature, an IHDR
of the expected size (8-bit RGB) and every chunk's CRC right; the PDF starts with %PDF-, ends
with %%EOF and holds a page of the expected size.

usage: check_skyplot.py SKY.svg SKY.png SKY.pdf WIDTH
"""
import struct
import sys
import xml.etree.ElementTree as ET
import zlib


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def main():
    svg_path, png_path, pdf_path, width = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    height = round(1.2 * width)

    root = ET.parse(svg_path).getroot()  # raises on malformed XML
    if root.tag != "{http://www.w3.org/2000/svg}svg":
        fail(f"{svg_path}: root element is {root.tag}, expected svg")
    if (root.get("width"), root.get("height")) != (str(width), str(height)):
        fail(f"{svg_path}: size {root.get('width')} x {root.get('height')}, expected {width} x {height}")
    images = root.findall(".//{http://www.w3.org/2000/svg}image")
    if not images:
        fail(f"{svg_path}: no embedded raster image")

    png = open(png_path, "rb").read()
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{png_path}: no PNG signature")
    pos, chunks = 8, []
    while pos < len(png):
        length, kind = struct.unpack(">I4s", png[pos:pos + 8])
        body = png[pos + 4:pos + 8 + length]
        (crc,) = struct.unpack(">I", png[pos + 8 + length:pos + 12 + length])
        if zlib.crc32(body) != crc:
            fail(f"{png_path}: bad CRC in chunk {kind!r} at byte {pos}")
        chunks.append((kind, png[pos + 8:pos + 8 + length]))
        pos += 12 + length
    if chunks[0][0] != b"IHDR" or chunks[-1][0] != b"IEND":
        fail(f"{png_path}: chunks {[k for k, _ in chunks]}, expected IHDR first and IEND last")
    w, h, depth, colour = struct.unpack(">IIBB", chunks[0][1][:10])
    if (w, h, depth, colour) != (width, height, 8, 2):
        fail(f"{png_path}: {w} x {h}, depth {depth}, colour type {colour}; expected {width} x {height} 8-bit RGB")

    pdf = open(pdf_path, "rb").read()
    if not pdf.startswith(b"%PDF-") or not pdf.rstrip().endswith(b"%%EOF"):
        fail(f"{pdf_path}: not a complete PDF (no %PDF- header or %%EOF trailer)")
    if f"/MediaBox [ 0 0 {width} {height} ]".encode() not in pdf:
        fail(f"{pdf_path}: no page of {width} x {height} pt")
    print(f"ok: SVG, PNG and PDF of {width} x {height}")


main()
