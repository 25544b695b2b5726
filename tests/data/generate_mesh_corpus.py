#!/usr/bin/env python3
"""Writes the mesh reader corpora (run from anywhere; output is committed).

mesh_malformed/: one file per class of malformed input found by fuzzing
(issues 13, 17, 18), and expected.tsv: file, a phrase the strict error must
contain, and what --lenient gives ('accept', or a phrase its error contains).
mesh_wellformed/: valid files in every format and variant; the tests count
their vertices and faces independently of the engine.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
BAD = os.path.join(HERE, "mesh_malformed")
GOOD = os.path.join(HERE, "mesh_wellformed")

TRI_V = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
TETRA_F = "f 1 2 3\nf 1 2 4\nf 2 3 4\nf 1 3 4\n"
TETRA = TRI_V + TETRA_F
P = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
F = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)]

expected = []


def bad(name, content, needle, lenient="same"):
    data = content.encode("latin-1") if isinstance(content, str) else content
    with open(os.path.join(BAD, name), "wb") as f:
        f.write(data)
    expected.append((name, needle, needle if lenient == "same" else lenient))


def good(name, content):
    data = content.encode("latin-1") if isinstance(content, str) else content
    with open(os.path.join(GOOD, name), "wb") as f:
        f.write(data)


def ply_header(fmt, nv, nf, extra_v="", face="property list uchar int vertex_indices\n"):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
            f"property float z\n{extra_v}element face {nf}\n{face}end_header\n")


def ply_ascii_body(points=P, faces=F):
    return "".join(f"{x} {y} {z}\n" for x, y, z in points) + "".join(
        f"3 {a} {b} {c}\n" for a, b, c in faces)


def ply_binary(points=P, faces=F, endian="<", nv=None, nf=None):
    fmt = "binary_little_endian" if endian == "<" else "binary_big_endian"
    head = ply_header(fmt, len(points) if nv is None else nv, len(faces) if nf is None else nf).encode()
    body = b"".join(struct.pack(endian + "3f", *p) for p in points)
    body += b"".join(struct.pack(endian + "B3i", 3, *f) for f in faces)
    return head + body


def stl_binary(tris, header=b"binary stl", count=None):
    head = header.ljust(80, b" ")[:80] + struct.pack("<I", len(tris) if count is None else count)
    body = b""
    for t in tris:
        body += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *c) for c in t) + b"\0\0"
    return head + body


def stl_ascii_facet(t, normal="0 0 1"):
    return (f"facet normal {normal}\n outer loop\n" + "".join(f"  vertex {x} {y} {z}\n" for x, y, z in t)
            + " endloop\nendfacet\n")


TETRA_TRIS = [[P[a], P[b], P[c]] for a, b, c in F]
STL_FACETS = "".join(stl_ascii_facet(t) for t in TETRA_TRIS)

# --- OBJ: face tokens that are not integers (issue 17) ---
for name, token in [("exponent", "1e99999"), ("dotted", "1.2.3"), ("dash", "1-2"), ("star", "2285*f"),
                    ("exp_slash", "1e39//165"), ("40_digits", "1" * 40), ("plus_minus", "+-1"), ("empty_v", "/1")]:
    bad(f"obj_face_{name}.obj", TRI_V + f"f {token} 2 3\n", "line 5")
# --- OBJ: indices out of range or overflowing (issues 13, 17) ---
for name, token, needle in [("range", "15821542", "only 4 vertices"), ("2p32_plus_3", "4294967299", "only 4 vertices"),
                            ("u32_max", "4294967295", "only 4 vertices"), ("2p63", "9223372036854775808", "64-bit"),
                            ("2p64_plus_1", "18446744073709551617", "64-bit"), ("1e20", "100000000000000000000", "64-bit"),
                            ("zero", "0", "start at 1"), ("before_first", "-5", "before the first")]:
    bad(f"obj_index_{name}.obj", TRI_V + f"f 1 2 {token}\n", needle)
bad("obj_texture_index_range.obj", TRI_V + "vt 0 0\nf 1/1 2/2 3/1\n", "texture coordinate")
bad("obj_normal_index_junk.obj", TRI_V + "vn 0 0 1\nf 1//1 2//x 3//1\n", "must be an integer")
# --- OBJ: coordinates with junk inside, non-finite, overflowing ---
bad("obj_coord_junk_tail.obj", "v 4.033580\x85\xfe\x13 0 0\n" + TRI_V[8:] + "f 1 2 3\n", "line 1, column 3")
bad("obj_coord_junk_inside.obj", "v -1.\x9a\x0b86062497 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "must be a number")
bad("obj_coord_nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "not finite")
bad("obj_coord_inf.obj", "v 0 -inf 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "not finite")
bad("obj_coord_float_overflow.obj", "v 1e39 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "32-bit float")
bad("obj_coord_double_overflow.obj", "v 1e99999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "overflows a double")
bad("obj_coord_hex.obj", "v 0x1p3 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "must be a number")
bad("obj_vertex_two_coords.obj", "v 1 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "3 vertex coordinates")
bad("obj_vertex_five_values.obj", "v 1 2 3 4 5\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "got 5 values")
bad("obj_normal_four_values.obj", TRI_V + "vn 0 0 1 1\n" + TETRA_F, "at most 3")
bad("obj_binary.obj", "v 0 0 0\n\0\0\x01garbage", "binary data")
# --- OBJ: structural defects that --lenient accepts (issue 18: CR-only still NaN-checked) ---
bad("obj_unknown_directive.obj", "vx 1 2 3\n" + TETRA, "unknown OBJ directive", "accept")
bad("obj_face_two_corners.obj", TETRA + "f 1 2\n", "fewer than 3 corners", "accept")
bad("obj_lone_cr.obj", TETRA.replace("\n", "\r"), "lone CR", "accept")
bad("obj_lone_cr_nan.obj", ("v 0 0 nan\n" + TETRA[8:]).replace("\n", "\r"), "not finite", "not finite")  # the lenient read fails too: its error, no offer
bad("obj_lone_cr_index.obj", (TRI_V + "f 1 2 4294967299\n").replace("\n", "\r"), "only 4 vertices", "only 4 vertices")
bad("obj_letter.obj", "Dear user,\nthis is not a mesh.\n", "not an OBJ mesh", "not an OBJ mesh")

# --- PLY: header grammar (issues 17, 18) ---
bad("ply_no_end_header.ply", "ply\nformat ascii 1.0\n", "end_header")
bad("ply_no_end_header_elements.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n" * 1, "end_header")
bad("ply_count_exponent.ply", ply_header("ascii", 4, "1e3") + ply_ascii_body(), "must be an integer")
bad("ply_count_negative.ply", ply_header("ascii", -4, 4) + ply_ascii_body(), "out of range")
bad("ply_count_overflow.ply", ply_header("ascii", "99999999999999999999", 4) + ply_ascii_body(), "64-bit")
bad("ply_count_beyond_int.ply", ply_header("ascii", 4, 4294967296) + ply_ascii_body(), "out of range")
bad("ply_count_huge.ply", ply_header("ascii", 2000000000, 4) + ply_ascii_body(), "truncated")
bad("ply_count_huge_binary.ply", ply_binary(nv=2000000000), "truncated")
bad("ply_property_twice.ply", ply_header("ascii", 4, 4, "property float x\n") + ply_ascii_body(), "declared twice")
bad("ply_element_twice.ply", ply_header("ascii", 4, 4).replace("end_header", "element face 1\nend_header")
    + ply_ascii_body(), "declared twice")
bad("ply_format_twice.ply", ply_header("ascii", 4, 4).replace("format ascii 1.0\n", "format ascii 1.0\n" * 2)
    + ply_ascii_body(), "second 'format'")
bad("ply_version.ply", ply_header("ascii", 4, 4).replace("1.0", "2.0") + ply_ascii_body(), "version")
bad("ply_unknown_keyword.ply", ply_header("ascii", 4, 4).replace("end_header", "elephant 3\nend_header")
    + ply_ascii_body(), "unknown PLY header keyword")
bad("ply_unknown_type.ply", ply_header("ascii", 4, 4).replace("float z", "flaot z") + ply_ascii_body(), "property type")
bad("ply_no_vertex.ply", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
    "no 'vertex' element")
bad("ply_garbage.ply", b"\x9c" * 2000, "first line must be 'ply'")
# --- PLY: ascii body ---
body = ply_ascii_body()
bad("ply_ascii_bad_token.ply", ply_header("ascii", 4, 4) + body.replace("1 0 0", "1 0x 0", 1), "must be a number")
bad("ply_ascii_int_nan.ply", ply_header("ascii", 4, 4) + body.replace("3 0 2 1", "3 0 NaN 1"), "must be an integer")
bad("ply_ascii_int_junk.ply", ply_header("ascii", 4, 4) + body.replace("3 0 2 1", "3 0 2\x852 1"), "must be an integer")
bad("ply_ascii_list_overflow.ply", ply_header("ascii", 4, 4) + body.replace("3 0 2 1", "300 0 2 1"), "out of range")
bad("ply_ascii_list_short.ply", ply_header("ascii", 4, 4) + body.replace("3 0 2 1", "4 0 2 1"), "before the end of the line")
bad("ply_ascii_extra_value.ply", ply_header("ascii", 4, 4) + body.replace("1 0 0", "1 0 0 7", 1), "unexpected '7'")
bad("ply_ascii_index_range.ply", ply_header("ascii", 4, 4) + body.replace("3 0 2 1", "3 0 2 9"), "declares 4 vertices")
bad("ply_ascii_index_2p32_plus_3.ply", ply_header("ascii", 4, 4) + body.replace("3 0 2 1", "3 0 2 4294967299"),
    "out of range")
bad("ply_ascii_nan.ply", ply_header("ascii", 4, 4) + body.replace("1 0 0", "1 nan 0", 1), "not finite")
bad("ply_ascii_truncated.ply", ply_header("ascii", 4, 4) + "".join(body.splitlines(True)[:7]), "truncated")
bad("ply_ascii_trailing.ply", ply_header("ascii", 4, 4) + body + "1 2 3\n", "after the last PLY element", "accept")
# --- PLY: binary body ---
whole = ply_binary()
bad("ply_binary_truncated.ply", whole[:-7], "truncated")
bad("ply_binary_nan.ply", ply_binary(points=[P[0], (1, float("nan"), 0), P[2], P[3]]), "vertex 1")
bad("ply_binary_big_endian_inf.ply", ply_binary(points=[P[0], P[1], (0, float("inf"), 0), P[3]], endian=">"),
    "vertex 2")
bad("ply_binary_index_range.ply", ply_binary(faces=[F[0], F[1], (1, 2, 4), F[3]]), "declares 4 vertices")
bad("ply_binary_index_negative.ply", ply_binary(faces=[F[0], (0, -1, 3), F[2], F[3]]), "vertex -1")
bad("ply_binary_trailing.ply", whole + b"\0\0\0", "bytes after the last PLY element", "accept")
bad("ply_binary_list_runs_past_end.ply", ply_binary()[:-13] + struct.pack("<B3i", 255, 0, 1, 2), "truncated")

# --- OFF (issues 17, 18) ---
OFF_BODY = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + "".join(f"3 {a} {b} {c}\n" for a, b, c in F)
bad("off_repeated_header.off", "OFF\nOFF\n4 4 0\n" + OFF_BODY, "vertex count must be an integer")
bad("off_negative_count.off", "OFF\n-4 4 0\n" + OFF_BODY, "out of range")
bad("off_negative_face_count.off", "OFF\n4 -1 0\n" + OFF_BODY, "out of range")
bad("off_count_1M9.off", "OFF\n1M9 4 0\n" + OFF_BODY, "must be an integer")
bad("off_count_overflow.off", "OFF\n99999999999999999999 4 0\n" + OFF_BODY, "64-bit")
bad("off_count_huge.off", "OFF\n2000000000 4 0\n" + OFF_BODY, "truncated")
bad("off_index_1M9.off", "OFF\n4 4 0\n" + OFF_BODY.replace("3 0 2 1", "3 0 1M9 1"), "must be an integer")
bad("off_index_range.off", "OFF\n4 4 0\n" + OFF_BODY.replace("3 0 2 1", "3 0 2 4"), "out of range")
bad("off_index_2p32_plus_3.off", "OFF\n4 4 0\n" + OFF_BODY.replace("3 0 2 1", "3 0 2 4294967299"), "out of range")
bad("off_short_face.off", "OFF\n4 4 0\n" + OFF_BODY.replace("3 0 2 1", "4 0 2 1"), "declares 4 corners")
bad("off_nan.off", "OFF\n4 4 0\n" + OFF_BODY.replace("1 0 0", "1 nan 0", 1), "not finite")
bad("off_vertex_extra.off", "OFF\n4 4 0\n" + OFF_BODY.replace("1 0 0", "1 0 0 1", 1), "unexpected '1'")
bad("off_truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1", "truncated")
bad("off_trailing.off", "OFF\n4 4 0\n" + OFF_BODY + "3 0 1 2\n", "after the last OFF face", "accept")
bad("off_binary.off", b"OFF BINARY\n" + struct.pack(">3i", 4, 4, 0), "binary OFF")
bad("off_not_off.off", "OFFICE\n4 4 0\n" + OFF_BODY, "not an OFF file")

# --- STL ascii grammar and values (issues 17, 18) ---
one = stl_ascii_facet(TETRA_TRIS[0])
rest = "".join(stl_ascii_facet(t) for t in TETRA_TRIS[1:])
bad("stl_ascii_no_endloop.stl", "solid t\n" + one.replace(" endloop\n", "") + rest + "endsolid t\n", "'endloop'")
bad("stl_ascii_no_endfacet.stl", "solid t\n" + one.replace("endfacet\n", "") + rest + "endsolid t\n", "'endfacet'")
bad("stl_ascii_extra_vertex.stl", "solid t\n" + one.replace(" endloop", "  vertex 1 1 1\n endloop") + rest
    + "endsolid t\n", "expected 'endloop'")
bad("stl_ascii_missing_vertex.stl", "solid t\n" + one.replace("  vertex 0 1 0\n", "", 1) + rest + "endsolid t\n",
    "expected 'vertex'")
bad("stl_ascii_bad_normal.stl", "solid t\n" + stl_ascii_facet(TETRA_TRIS[0], "0 0 1x") + rest + "endsolid t\n",
    "must be a number")
bad("stl_ascii_nan.stl", "solid t\n" + one.replace("vertex 1 0 0", "vertex 1 nan 0") + rest + "endsolid t\n",
    "not finite")
bad("stl_ascii_no_endsolid.stl", "solid t\n" + STL_FACETS, "endsolid", "accept")
bad("stl_ascii_lone_cr.stl", ("solid t\n" + STL_FACETS + "endsolid t\n").replace("\n", "\r"), "lone CR", "accept")
bad("stl_ascii_truncated.stl", "solid t\n" + one[:30], "truncated")
bad("stl_ascii_after_endsolid.stl", "solid t\n" + STL_FACETS + "endsolid t\nfacet\n", "after 'endsolid'")
# --- STL binary ---
bstl = stl_binary(TETRA_TRIS)
bad("stl_binary_nan.stl", stl_binary([TETRA_TRIS[0], [(0, 0, 0), (float("nan"), 0, 0), (0, 0, 1)]]
                                      + TETRA_TRIS[2:]), "triangle 1 corner 1")
bad("stl_binary_truncated.stl", bstl[:-10], "truncated")
bad("stl_binary_count_huge.stl", stl_binary(TETRA_TRIS, count=4000000000), "truncated")
bad("stl_binary_trailing.stl", bstl + b"\0" * 7, "bytes after the last binary STL triangle", "accept")
bad("stl_binary_short_header.stl", b"\x01\x02" * 20, "at least 84 bytes")

with open(os.path.join(BAD, "expected.tsv"), "w") as f:
    f.write("# file\tphrase of the strict error\t--lenient: accept, or a phrase of its error\n")
    for row in expected:
        f.write("\t".join(row) + "\n")

# --- well-formed files in every format ---
good("tetra.obj", "# a tetrahedron\r\nmtllib /dev/zero\r\no tetra\r\ng all\r\ns off\r\nusemtl none\r\n"
     + "v 0 0 0 1 0 0\r\nv 1.0 0 0 0 1 0\r\nv 0 +1 0 0 0 1\r\nv 0 0 1e0 1 1 1\r\nvt 0 0\r\nvn 0 0 1\r\n"
     + "f 1/1/1 2/1/1 3/1/1 # trailing comment\r\nf -4//1 -3//1 -1//1\r\nf 2/1 3/1 4/1\r\nf 1 3 4\r\n")
good("quads.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
     "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nl 1 2\np 3\n")
good("tetra_ascii.ply", ply_header("ascii", 4, 4, "property uchar red\nproperty uchar green\nproperty uchar blue\n")
     .replace("format ascii 1.0\n", "format ascii 1.0\ncomment made by hand\n")
     + "".join(f"{x} {y} {z} 255 {i * 60} 0\n" for i, (x, y, z) in enumerate(P))
     + "".join(f"3 {a} {b} {c}\n" for a, b, c in F))
good("tetra_binary_le.ply", ply_binary())
good("tetra_binary_be.ply", ply_binary(endian=">"))
good("tetra.off", "OFF\n# counts\n4 4 6\n" + OFF_BODY)
good("tetra_counts_on_keyword_line.off", "OFF 4 4 0\n" + OFF_BODY.replace("3 0 2 1", "3 0 2 1 255 0 0"))
good("tetra_coff.off", "COFF\n4 4 0\n" + "".join(f"{x} {y} {z} 255 0 0 255\n" for x, y, z in P)
     + "".join(f"3 {a} {b} {c}\n" for a, b, c in F))
good("tetra_ascii.stl", "solid tetra\n" + STL_FACETS + "endsolid tetra\n")
good("tetra_ascii_upper.stl", ("solid tetra\n" + STL_FACETS + "endsolid tetra\n").upper())
good("tetra_binary.stl", bstl)
good("tetra_binary_solid_header.stl", stl_binary(TETRA_TRIS, header=b"solid but binary"))
