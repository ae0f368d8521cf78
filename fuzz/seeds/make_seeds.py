#!/usr/bin/env python3
"""Writes the seed inputs of every fuzz target into fuzz/seeds/<target>/.

Small valid files (cube, tetrahedron, ASCII and binary STL, a plan with grasps, a camera, both
pose forms) and the kinds of broken file met in practice: truncated binary STL, binary headers
declaring absurd triangle counts, triangle soups, NaN/inf vertices, faces indexing missing
vertices, negative indices, empty and non-UTF-8 files, cut-off JSON, wrong shapes and types.

With --fixtures DIR (the repository's ../shared/fixtures) it also writes short excerpts of two
MIT-licensed trimesh models (fuze.obj, featuretype.STL): a few hundred triangles each, whole and
cut off mid-record. Whole fixture files are never copied. Run from anywhere:

    python3 fuzz/seeds/make_seeds.py --fixtures ../shared/fixtures
"""

import argparse
import json
import math
import struct
from pathlib import Path

SEEDS = Path(__file__).resolve().parent


def write(target, name, data):
    d = SEEDS / target
    d.mkdir(parents=True, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    (d / name).write_bytes(data)


# ---------------------------------------------------------------- meshes

CUBE_V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
# Outward counter-clockwise quads of the unit cube (1-based OBJ indices).
CUBE_F = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]
TET_V = [(0, 0, 0), (0.05, 0, 0), (0, 0.05, 0), (0, 0, 0.05)]
TET_F = [(1, 3, 2), (1, 2, 4), (1, 4, 3), (2, 3, 4)]


def obj(vs, fs, extra=""):
    lines = [f"v {x} {y} {z}" for x, y, z in vs]
    lines += ["f " + " ".join(str(i) for i in f) for f in fs]
    return extra + "\n".join(lines) + "\n"


def tris_of(vs, fs):
    out = []
    for f in fs:
        for k in range(1, len(f) - 1):
            out.append([vs[f[0] - 1], vs[f[k] - 1], vs[f[k + 1] - 1]])
    return out


def stl_ascii(tris, name="t", fmt="{:.6e}"):
    out = [f"solid {name}"]
    for t in tris:
        out.append("  facet normal 0 0 0")
        out.append("    outer loop")
        for v in t:
            out.append("      vertex " + " ".join(fmt.format(c) for c in v))
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def stl_binary(tris, header=b"binary seed", count=None):
    out = bytearray(header.ljust(80, b" ")[:80])
    out += struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0)
        for v in t:
            out += struct.pack("<3f", *v)
        out += b"\0\0"
    return bytes(out)


def mesh_seeds():
    w = lambda name, data: write("obj", name, data)
    w("cube.obj", obj(CUBE_V, CUBE_F, "# unit cube, quads\n"))
    w("cube_crlf.obj", obj(CUBE_V, CUBE_F).replace("\n", "\r\n"))
    w("cube_inverted.obj", obj(CUBE_V, [tuple(reversed(f)) for f in CUBE_F]))
    w(
        "tetrahedron_vt_vn.obj",
        "mtllib tet.mtl\no tet\n"
        + "".join(f"v {x} {y} {z}\n" for x, y, z in TET_V)
        + "vt 0 0\nvt 1 0\nvt 0 1\n"
        + "vn 0 0 -1\nvn 0 -1 0\nvn -1 0 0\nvn 0.577 0.577 0.577\n"
        + "usemtl red\ns 1\n"
        + "f 1/1/1 3/3/1 2/2/1\nf 1/1/2 2/2/2 4/3/2\nf 1//3 4//3 3//3\nf 2/2 3/3 4/1\n",
    )
    w(
        "tetrahedron_colours.obj",
        "".join(f"v {x} {y} {z} 0.5 0.25 1\n" for x, y, z in TET_V)
        + "".join("f " + " ".join(map(str, f)) + "\n" for f in TET_F),
    )
    w(
        "negative_indices.obj",
        "".join(f"v {x} {y} {z}\n" for x, y, z in TET_V)
        + "f -4 -2 -3\nf -4 -3 -1\nf -4 -1 -2\nf -3 -2 -1\n",
    )
    w("two_objects.obj", "o a\n" + obj(TET_V, TET_F) + "g b\n" + obj([(x + 1, y, z) for x, y, z in TET_V], [tuple(i + 4 for i in f) for f in TET_F]))
    # Broken in the ways real files are.
    w("empty.obj", b"")
    w("comments_only.obj", "# exported by nothing\n\n   \n")
    w("vertices_and_lines_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\np 1\n")
    w("face_missing_vertex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n")
    w("face_before_vertices.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")
    w("negative_index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n")
    w("zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
    w("huge_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\nf 1 2 4294967297\n")
    w("nan_vertex.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n")
    w("inf_vertex.obj", "v 0 0 0\nv 1e400 0 0\nv 0 -inf 0\nf 1 2 3\n")
    w("huge_coordinates.obj", obj([(x * 1e300, y * -1e300, z * 1e300) for x, y, z in CUBE_V], CUBE_F))
    w("tiny_coordinates.obj", obj([(x * 1e-300, y * 1e-300, z * 1e-300) for x, y, z in CUBE_V], CUBE_F))
    w("bad_number.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n")
    w("missing_coordinate.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    w("mixed_colours.obj", "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0 1\nf 1 2 3\n")
    w("all_degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\nf 1 1 2\n")
    w("two_vertex_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\nf 1\nf\n")
    w("bad_face_token.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/2/3/4 2// x\n")
    w("not_utf8.obj", b"v 0 0 0\nv 1 0 0\xff\xfe\nv 0 1 0\nf 1 2 3\n")
    w("nul_bytes.obj", b"v 0 0 0\0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    w("non_manifold_fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n")
    w("duplicate_faces.obj", obj(TET_V, TET_F + TET_F + [tuple(reversed(f)) for f in TET_F]))
    soup = []
    for k in range(12):
        o = (k * 0.1, (k % 3) * 0.07, (k % 5) * 0.03)
        soup.append([(o[0], o[1], o[2]), (o[0] + 0.02, o[1], o[2]), (o[0], o[1] + 0.02, o[2] + 0.01)])
    w("triangle_soup.obj", obj([v for t in soup for v in t], [(3 * k + 1, 3 * k + 2, 3 * k + 3) for k in range(len(soup))]))

    w = lambda name, data: write("stl", name, data)
    tet = tris_of(TET_V, TET_F)
    cube = tris_of(CUBE_V, CUBE_F)
    w("tetrahedron_ascii.stl", stl_ascii(tet, "tet"))
    w("cube_ascii_nameless_indented.stl", "\n\n  " + stl_ascii(cube, "").replace("solid \n", "solid\n", 1).replace("endsolid ", "endsolid"))
    w("tetrahedron_binary.stl", stl_binary(tet))
    w("cube_binary_solid_header.stl", stl_binary(cube, b"solid exported_by_cad_tool"))
    w("cube_binary_unwelded_soup.stl", stl_binary(soup))
    tb = stl_binary(cube)
    w("truncated_binary.stl", tb[: len(tb) - 23])
    w("truncated_binary_solid_header.stl", stl_binary(cube, b"solid x")[:-50])
    w("huge_count_binary.stl", stl_binary(tet, count=0xFFFFFFFF))
    w("count_overflows_size.stl", stl_binary(tet, count=0x05555555))
    w("count_zero_with_records.stl", stl_binary(tet, count=0))
    w("count_zero_no_records.stl", stl_binary([]))
    w("header_only_83_bytes.stl", stl_binary([])[:83])
    w("empty.stl", b"")
    w("nan_binary.stl", stl_binary([[(0, 0, 0), (math.nan, 0, 0), (0, 1, 0)]]))
    w("inf_binary.stl", stl_binary([[(0, 0, 0), (math.inf, 0, 0), (0, -math.inf, 0)]]))
    w("degenerate_binary.stl", stl_binary([[(1, 1, 1)] * 3] * 4))
    w("inf_ascii.stl", stl_ascii([[(0, 0, 0), (1e39, 0, 0), (0, 1, 0)]], fmt="{:g}"))
    w("nan_ascii.stl", stl_ascii([[(0, 0, 0), (1, 0, 0), (0, 1, 0)]]).replace("1.000000e+00", "nan", 1))
    a = stl_ascii(cube, "cut")
    w("truncated_ascii.stl", a[: len(a) // 2])
    w("ascii_bad_keyword.stl", a.replace("outer loop", "outerloop", 3))
    w("ascii_four_vertices.stl", stl_ascii(tet).replace("    endloop", "      vertex 0 0 0\n    endloop", 1))
    w("ascii_no_endsolid.stl", a.rsplit("endsolid", 1)[0])
    w("ascii_words_only.stl", "solid\nfacet normal a b c\nouter loop\nvertex x y z\n")
    w("not_utf8_ascii.stl", b"solid \xff\xfe\nfacet normal 0 0 1\n")
    w("solid_word_only.stl", b"solid")


def fixture_seeds(fixtures):
    """Excerpts of two MIT-licensed trimesh models (a few hundred triangles, not whole files)."""
    fuze = (fixtures / "trimesh" / "fuze.obj").read_text().splitlines()
    kinds = {"v": [], "vt": [], "vn": [], "f": []}
    for line in fuze:
        word = line.split(" ", 1)[0]
        if word in kinds:
            kinds[word].append(line)
    faces = kinds["f"][:300]
    top = [0, 0, 0]
    for f in faces:
        for corner in f.split()[1:]:
            for slot, s in enumerate(corner.split("/")):
                if s:
                    top[slot] = max(top[slot], int(s))
    head = "# first 300 faces of trimesh's fuze.obj (MIT licence), vertices they use\n"
    body = kinds["v"][: top[0]] + kinds["vt"][: top[1]] + kinds["vn"][: top[2]] + faces
    text = head + "\n".join(body) + "\n"
    write("obj", "fuze_300_faces.obj", text)
    write("obj", "fuze_300_faces_cut_mid_line.obj", text[: int(len(text) * 0.93)])
    # The vertex list cut short: faces refer to vertices the file no longer has.
    short = head + "\n".join(kinds["v"][: top[0] - 20] + faces) + "\n"
    write("obj", "fuze_vertices_cut_short.obj", short)

    stl = (fixtures / "trimesh" / "featuretype.STL").read_bytes()
    declared = struct.unpack("<I", stl[80:84])[0]
    n = 300
    records = stl[84 : 84 + 50 * n]
    write("stl", "featuretype_300.stl", stl[:80] + struct.pack("<I", n) + records)
    # An interrupted download: the header still declares all its triangles.
    cut = stl[:80] + struct.pack("<I", declared) + stl[84 : 84 + 50 * 1000 + 17]
    write("stl", "featuretype_1000_interrupted.stl", cut)


# ---------------------------------------------------------------- JSON

def rows(m):
    return [m[0:4], m[4:8], m[8:12], m[12:16]]


ROT_X_180 = [1, 0, 0, 0.01, 0, -1, 0, 0.02, 0, 0, -1, 0.08, 0, 0, 0, 1]
S = math.sqrt(0.5)
ROT_Z_90 = [0, -1, 0, 0.0, 1, 0, 0, 0.0, 0, 0, 1, 0.05, 0, 0, 0, 1]


def plan_grasp(m, width, contacts):
    return {
        "contacts": contacts,
        "normals": [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        "width": width,
        "score": 0.73,
        "normalized_score": 1.0,
        "roll_index": 2,
        "roll_angle": 1.5707963267948966,
        "X_OG": rows(m),
        "round": 0,
    }


def json_seeds():
    w = lambda name, value: write("plan_grasps", name, value if isinstance(value, (str, bytes)) else json.dumps(value, indent=1))
    c = [[0.02, 0.0, 0.06], [-0.02, 0.0, 0.06]]
    plan = {
        "params": {"mesh": "pawn.obj", "scale": 1.0, "metric": "ferrari-canny", "mu": 0.5, "seed": 42},
        "mesh_report": {"vertices": 6121, "triangles": 12238, "closed": False},
        "grasps": [plan_grasp(ROT_X_180, 0.04, c), plan_grasp(ROT_Z_90, 0.031, [[0.0, 0.015, 0.05], [0.0, -0.016, 0.05]])],
        "counts": {"sampled": 1000, "feasible": 2},
        "stop": "found_top",
        "message": "",
        "warnings": [],
    }
    w("plan.json", plan)
    w("plan_compact.json", json.dumps(plan, separators=(",", ":")))
    w("bare_list_flat.json", [{"X_OG": ROT_X_180, "width": 0.03, "score": 1.5}, {"X_OG": rows(ROT_Z_90)}])
    w("score_contacts_only.json", {"grasps": [{"contacts": c}, {"contacts": [[0, 0, 0.1], [0, 0.03, 0.1]], "normals": []}]})
    w("empty_grasps.json", {"grasps": []})
    w("empty_list.json", [])
    w("grasps_not_array.json", {"grasps": {"X_OG": rows(ROT_X_180)}})
    w("three_contacts.json", {"grasps": [{"contacts": c + [[0, 0, 0]], "X_OG": rows(ROT_X_180), "width": 0.02}]})
    w("missing_width.json", {"grasps": [{"X_OG": rows(ROT_X_180), "contacts": c}]})
    w("negative_width.json", {"grasps": [{"X_OG": rows(ROT_X_180), "width": -0.01, "contacts": c}]})
    w("zero_width.json", {"grasps": [{"X_OG": rows(ROT_X_180), "width": 0.0, "contacts": c}]})
    w("width_string.json", {"grasps": [{"X_OG": rows(ROT_X_180), "width": "4 cm", "contacts": c}]})
    scaled = [2 * v if i < 12 and i % 4 != 3 else v for i, v in enumerate(ROT_X_180)]
    w("scaled_rotation.json", {"grasps": [{"X_OG": rows(scaled), "width": 0.02, "contacts": c}]})
    mirror = list(ROT_Z_90)
    mirror[10] = -1
    w("reflection.json", {"grasps": [{"X_OG": rows(mirror), "width": 0.02, "contacts": c}]})
    bottom = list(ROT_Z_90)
    bottom[12] = 0.5
    w("bad_bottom_row.json", {"grasps": [{"X_OG": rows(bottom), "width": 0.02, "contacts": c}]})
    w("x_og_3_rows.json", {"grasps": [{"X_OG": rows(ROT_Z_90)[:3], "width": 0.02, "contacts": c}]})
    w("x_og_15_numbers.json", [{"X_OG": ROT_Z_90[:15], "width": 0.02}])
    w("x_og_ragged_rows.json", {"grasps": [{"X_OG": [[1, 0, 0], [0, 1, 0, 0, 9], [0, 0, 1, 0], [0, 0, 0, 1]], "width": 0.02}]})
    w("x_og_null_entry.json", '{"grasps":[{"X_OG":[[1,0,0,0],[0,null,0,0],[0,0,1,0],[0,0,0,1]],"width":0.02,"contacts":[[0,0,0],[1,1,1]]}]}')
    w("huge_translation.json", {"grasps": [{"X_OG": rows([1, 0, 0, 1e308, 0, 1, 0, -1e308, 0, 0, 1, 1e308, 0, 0, 0, 1]), "width": 1e308, "contacts": [[1e308, -1e308, 0], [0, 0, 0]]}]})
    # Entries near 1e200: R^T R holds inf - inf = NaN, which once slipped past a `> 1e-6`
    # rotation check in `simulate --grasps` and hung Rotation3::from_matrix.
    w("nan_rotation_check.json", '{"grasps":[{"X_OG":[[1e200,1e200,0,0],[-1e200,1e200,0,0],[0,0,1,0],[0,0,0,1]],"width":0.02}]}')
    w("number_overflow.json", '{"grasps":[{"X_OG":[[1,0,0,1e400],[0,1,0,0],[0,0,1,0],[0,0,0,1]],"width":0.02,"contacts":[[1e400,0,0],[0,0,0]]}]}')
    w("nan_literal.json", '{"grasps":[{"X_OG":[[NaN,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],"width":0.02}]}')
    w("truncated.json", json.dumps(plan)[:300])
    w("trailing_garbage.json", json.dumps(plan) + "\n}{")
    w("deep_nesting.json", "[" * 200 + "]" * 200)
    w("deep_nesting_in_grasps.json", '{"grasps":' + "[" * 130 + "]" * 130 + "}")
    w("null.json", "null")
    w("empty.json", "")
    w("utf8_bom.json", "\ufeff" + json.dumps(plan))
    w("not_utf8.json", b'{"grasps":[{"X_OG":"\xff\xfe","width":0.02}]}')
    w("duplicate_keys.json", '{"grasps":[],"grasps":[{"contacts":[[0,0,0],[1,0,0]]}]}')

    w = lambda name, value: write("camera", name, value if isinstance(value, (str, bytes)) else json.dumps(value, indent=1))
    # Looking straight down from 1 m above the table: x_C = x_W, y_C = -y_W, z_C = -z_W.
    down = [1, 0, 0, 0.6, 0, -1, 0, 0.1, 0, 0, -1, 1.0, 0, 0, 0, 1]
    cam = {"width": 1280, "height": 800, "K": [400, 0, 640, 0, 400, 400, 0, 0, 1], "D": [0.01, -0.02, 0.001, 0.0005, 0.0], "X_WC": down}
    w("camera.json", cam)
    w("camera_extra_fields.json", dict(cam, distortion_model="plumb_bob", frame_id="head_camera"))
    w("camera_wild_distortion.json", dict(cam, D=[1e6, -1e9, 5.0, -5.0, 1e12]))
    w("camera_d_two.json", dict(cam, D=[0, 0]))
    w("camera_k_lower.json", dict(cam, K=[400, 0, 640, 3, 400, 400, 0, 0, 1]))
    w("camera_negative_fx.json", dict(cam, K=[-400, 0, 640, 0, 400, 400, 0, 0, 1]))
    w("camera_zero_width.json", dict(cam, width=0))
    w("camera_negative_height.json", dict(cam, height=-800))
    w("camera_width_overflow.json", dict(cam, width=4294967296))
    w("camera_width_float.json", dict(cam, width=1280.5))
    w("camera_not_rigid.json", dict(cam, X_WC=[2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]))
    w("camera_pose_rows.json", dict(cam, X_WC=rows(down)))
    w("camera_huge_numbers.json", dict(cam, K=[1e308, 1e308, 1e308, 0, 1e308, -1e308, 0, 0, 1], X_WC=[1, 0, 0, 1e308, 0, 1, 0, 1e308, 0, 0, 1, -1e308, 0, 0, 0, 1]))
    w("camera_missing_k.json", {k: v for k, v in cam.items() if k != "K"})
    w("camera_strings.json", dict(cam, K=["400"] * 9))
    w("camera_truncated.json", json.dumps(cam)[:70])
    w("camera_empty.json", "")
    w("camera_array.json", [cam])

    w = lambda name, value: write("object_pose", name, value if isinstance(value, (str, bytes)) else json.dumps(value, indent=1))
    X_BO = [0, -1, 0, 0.7, 1, 0, 0, 0.3, 0, 0, 1, -0.2, 0, 0, 0, 1]
    w("pose_matrix_flat.json", {"X_BO": X_BO})
    w("pose_matrix_rows.json", {"X_BO": rows(X_BO)})
    w("pose_quaternion.json", {"position": [0.7, 0.3, -0.2], "quaternion_xyzw": [0, 0, S, S]})
    w("pose_quaternion_almost_unit.json", {"position": [0.7, 0.3, -0.2], "quaternion_xyzw": [0, 0, 0.7075, 0.7075]})
    w("pose_quaternion_not_unit.json", {"position": [0.7, 0.3, -0.2], "quaternion_xyzw": [0, 0, 1, 1]})
    w("pose_quaternion_zero.json", {"position": [0.7, 0.3, -0.2], "quaternion_xyzw": [0, 0, 0, 0]})
    w("pose_both_forms.json", {"X_BO": X_BO, "position": [0, 0, 0], "quaternion_xyzw": [0, 0, 0, 1]})
    w("pose_position_only.json", {"position": [0.7, 0.3, -0.2]})
    w("pose_position_two.json", {"position": [0.7, 0.3], "quaternion_xyzw": [0, 0, 0, 1]})
    w("pose_unknown_field.json", {"X_BO": X_BO, "frame": "base"})
    w("pose_reflection.json", {"X_BO": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1]})
    w("pose_bad_bottom_row.json", {"X_BO": X_BO[:12] + [0, 0, 1, 1]})
    w("pose_15_numbers.json", {"X_BO": X_BO[:15]})
    w("pose_huge.json", {"X_BO": [1e308, 1e308, 0, 1e308, -1e308, 1e308, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]})
    w("pose_huge_position.json", {"position": [1e308, -1e308, 1e308], "quaternion_xyzw": [0, 0, 0, 1]})
    w("pose_overflow.json", '{"X_BO":[1,0,0,1e999,0,1,0,0,0,0,1,0,0,0,0,1]}')
    w("pose_empty_object.json", {})
    w("pose_empty.json", "")
    w("pose_truncated.json", json.dumps({"X_BO": X_BO})[:40])
    w("pose_not_utf8.json", b'{"X_BO": "\xc3\x28"}')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fixtures", type=Path, help="../shared/fixtures, for the trimesh excerpts")
    args = ap.parse_args()
    mesh_seeds()
    json_seeds()
    if args.fixtures:
        fixture_seeds(args.fixtures)


if __name__ == "__main__":
    main()
