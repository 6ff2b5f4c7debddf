#!/usr/bin/env python3
"""Writes the malformed-input corpus into tests/corpus/ from small valid seeds.

tests/corpus/seeds/   valid files every mutation starts from (a test checks that they load)
tests/corpus/cases/   the malformed files, plus the side files some of them reference
tests/corpus/manifest.json  case file name -> a fragment its error message must contain ("" = any)
tests/corpus/valid/   valid files that load with a warning (valid but unsupported parts dropped), and
                      valid.json: file name -> a fragment of that warning

Deterministic (no randomness): running it again rewrites the same bytes. Standard library only.
Usage: python3 tools/make_corpus.py [--out tests/corpus]
"""
import argparse
import base64
import json
import os
import shutil
import struct
import zlib

# ---------------------------------------------------------------- seeds


def png(width, height, rgb=None, idat=None):
    """A PNG; `idat` overrides the compressed pixel data (to forge sizes a decoder must refuse)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    if idat is None:
        rows = b"".join(b"\x00" + bytes(rgb[y * width * 3:(y + 1) * width * 3]) for y in range(height))
        idat = zlib.compress(rows)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


TEX_PNG = png(2, 2, [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255])
HUGE_PNG = png(16400, 16400, idat=zlib.compress(b"\x00" * 64))
ENORMOUS_PNG = png(100000000, 100000000, idat=zlib.compress(b"\x00" * 64))
WIDE_PNG = png(20000, 4, idat=zlib.compress(b"\x00" * 64))
CORRUPT_PNG = TEX_PNG[:40] + b"\x00" * 16
# A baseline JPEG start: SOI, then an SOF0 frame header claiming 65000 x 65000 pixels, then nothing.
HUGE_JPEG = b"\xff\xd8" + b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, 65000, 65000, 1) + b"\x01\x11\x00" + b"\xff\xd9"

QUAD_OBJ = """# seed: a unit quad with a textured material
mtllib quad.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
usemtl paint
f 1/1/1 2/2/1 3/3/1 4/4/1
"""
QUAD_MTL = "newmtl paint\nKd 0.5 0.6 0.7\nmap_Kd tex.png\n"

POSITIONS = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]
NORMALS = [0, 0, 1] * 4
INDICES = [0, 1, 2, 0, 2, 3]
BIN = struct.pack("<12f", *POSITIONS) + struct.pack("<12f", *NORMALS) + struct.pack("<6H", *INDICES)
POS_AT, IDX_AT = 0, 96  # byte offsets of the position and index data in BIN


def gltf_doc(uri):
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "quad"}],
        "meshes": [{"name": "quad", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"name": "paint", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.6, 0.7, 1]}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 12},
        ],
        "buffers": [{"byteLength": len(BIN), **({"uri": uri} if uri is not None else {})}],
    }


def data_uri(data, mime="application/octet-stream"):
    return f"data:{mime};base64," + base64.b64encode(data).decode()


def glb(doc, binary, *, magic=b"glTF", version=2, total=None, json_len=None, json_type=0x4E4F534A,
        bin_len=None, bin_type=0x004E4942):
    j = json.dumps(doc, separators=(",", ":")).encode()
    j += b" " * (-len(j) % 4)
    b = binary + b"\x00" * (-len(binary) % 4)
    body = struct.pack("<II", len(j) if json_len is None else json_len, json_type) + j
    body += struct.pack("<II", len(b) if bin_len is None else bin_len, bin_type) + b
    size = 12 + len(body)
    return magic + struct.pack("<II", version, size if total is None else total) + body


SCENE_JSON = {
    "meshes": [{"path": "quad.obj", "name": "quad", "transform": {"translate": [0, 0, 1]}}],
    "materials": {"paint": {"albedo": [0.2, 0.3, 0.4]}},
    "lights": [{"type": "point", "position": [0.5, 0.5, 2], "intensity": [1, 1, 1]}],
    "cameras": [{"name": "default", "eye": [0.5, 0.5, 4], "target": [0.5, 0.5, 0], "fov": 45}],
}

# ---------------------------------------------------------------- cases

cases = {}  # name -> (bytes, expected fragment)
valid = {}  # name -> (bytes, expected warning fragment): files that must load
sides = {}  # side files the cases reference


def add(name, data, expect=""):
    assert name not in cases, name
    cases[name] = (data.encode() if isinstance(data, str) else data, expect)


def dumps(doc):
    return json.dumps(doc, separators=(",", ":"))


def obj_cases():
    lines = QUAD_OBJ.splitlines(keepends=True)
    # Truncated inside a vertex line, before any face: a coordinate goes missing.
    for i, cut in enumerate(["v 0", "v 0 0", "v 1 0", "v 1", "v 1 1", "v 0 1", "vn 0 0", "vn 1"]):
        add(f"obj_truncated_{i}.obj", "".join(lines[:2]) + cut + "\n", "too few coordinates")
    for i, cut in enumerate(["v", "vn", "vt", "f", "usemtl"]):  # a bare keyword: no data, so no triangles
        add(f"obj_truncated_keyword_{i}.obj", "".join(lines[:2]) + cut + "\n", "no triangles")
    for i, face in enumerate(["f 1 2", "f 1 2 3 x", "f 1/", "f /1 2 3", "f 1 2 3/9"]):  # cut inside the face line
        add(f"obj_truncated_face_{i}.obj", "".join(lines[:6]) + face + "\n", "")
    add("obj_truncated_mid_number.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1e", "not a number")
    bad = ["nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e999", "-1e400", "3.5e38"]
    for i, token in enumerate(bad):
        for axis in range(3):
            coords = ["1", "1", "0"]
            coords[axis] = token
            add(f"obj_nonfinite_{i}_{axis}.obj", f"v 0 0 0\nv 1 0 0\nv {' '.join(coords)}\nf 1 2 3\n", "NaN or infinite")
    for i, token in enumerate(["abc", "1.0.0", "0x10", "--1", "1e", "1,5", "+-2", "1..2", "\x00"]):
        add(f"obj_not_a_number_{i}.obj", f"v 0 0 0\nv 1 0 0\nv 1 {token} 0\nf 1 2 3\n", "not a number")
    add("obj_vn_nan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn nan 0 1\nf 1//1 2//1 3//1\n", "NaN or infinite")
    add("obj_vt_inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt inf 0\nf 1/1 2/1 3/1\n", "NaN or infinite")
    tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    for i, face in enumerate(["f 1 2 4", "f 1 2 99", "f 1 2 4294967295", "f -4 1 2", "f -99 1 2", "f 1 2 2147483647",
                              "f 1 2 -4294967297", "f 1 2 3 4"]):
        add(f"obj_index_range_{i}.obj", tri + face + "\n", "out of range")
    add("obj_index_overflow.obj", tri + "f 1 2 99999999999999999999\n", "not an integer")
    add("obj_index_zero.obj", tri + "f 0 1 2\n", "out of range")
    add("obj_index_text.obj", tri + "f 1 2 three\n", "not an integer")
    add("obj_index_before_vertex.obj", "v 0 0 0\nf 1 2 3\nv 1 0 0\nv 0 1 0\n", "out of range")
    add("obj_texcoord_range.obj", tri + "vt 0 0\nf 1/1 2/5 3/1\n", "out of range")
    add("obj_normal_range.obj", tri + "vn 0 0 1\nf 1//1 2//1 3//7\n", "out of range")
    add("obj_normal_negative_range.obj", tri + "vn 0 0 1\nf 1//-5 2//1 3//1\n", "out of range")
    for i, text in enumerate(["", "# only a comment\n", tri, tri + "l 1 2\n", tri + "p 1 2 3\n", tri + "f 1 2\n",
                              "\n\n\n", "g empty\nusemtl x\n"]):
        add(f"obj_empty_{i}.obj", text, "no triangles")
    for i, (ref, expect) in enumerate([("../x.mtl", "leaves the folder"), ("../../../../etc/passwd", "leaves the folder"),
                                       ("/etc/passwd", "absolute path"), ("sub/../../x.mtl", "leaves the folder"),
                                       ("./../cases/../../x.mtl", "leaves the folder")]):
        add(f"obj_mtllib_escape_{i}.obj", f"mtllib {ref}\n" + tri + "usemtl a\nf 1 2 3\n", expect)
    for i, (ref, expect) in enumerate([("../tex.png", "leaves the folder"), ("/etc/hostname", "absolute path"),
                                       ("huge.png", "max_texture_size"), ("wide.png", "max_texture_size"),
                                       ("enormous.png", "cannot be decoded"),
                                       ("corrupt.png", "cannot be decoded"), ("missing.png", "not found"),
                                       ("huge.jpg", "max_texture_size"), ("not_an_image.png", "cannot be decoded")]):
        mtl = f"obj_texture_{i}.mtl"
        sides[mtl] = f"newmtl a\nKd 0.5 0.5 0.5\nmap_Kd {ref}\n".encode()
        add(f"obj_texture_{i}.obj", f"mtllib {mtl}\n" + tri + "usemtl a\nf 1 2 3\n", expect)
    # MTL dissolve: a map_d path out of the folder, and a d (or 1 - Tr) outside [0, 1].
    for i, (line, expect) in enumerate([("map_d ../tex.png", "leaves the folder"), ("map_d /etc/hostname", "absolute path"),
                                        ("d 1.5", "outside [0, 1]"), ("d -0.1", "outside [0, 1]"),
                                        ("Tr -0.5", "outside [0, 1]"), ("Tr 2", "outside [0, 1]")]):
        mtl = f"obj_dissolve_{i}.mtl"
        sides[mtl] = f"newmtl a\nKd 0.5 0.5 0.5\n{line}\n".encode()
        add(f"obj_dissolve_{i}.obj", f"mtllib {mtl}\n" + tri + "usemtl a\nf 1 2 3\n", expect)
    sides["obj_emission.mtl"] = b"newmtl glow\nKd 0.5 0.5 0.5\nKe -5 1 1\n"
    add("obj_negative_emission.obj", "mtllib obj_emission.mtl\n" + tri + "usemtl glow\nf 1 2 3\n", "negative")
    ring = "".join(f"v {x} {y} 0\n" for x, y in [(1000 * (i % 2) + i, i) for i in range(300)])
    add("obj_polygon_300.obj", ring + "f " + " ".join(str(i + 1) for i in range(300)) + "\n", "255 vertices")
    add("obj_binary_garbage.obj", bytes(range(256)) * 4)


def gltf_cases():
    base = gltf_doc(data_uri(BIN))
    text = dumps(base)

    def mutated(name, change, expect="", binary=None):
        doc = json.loads(text)
        if binary is not None:
            doc["buffers"][0]["uri"] = data_uri(binary)
        change(doc)
        add(name, dumps(doc), expect)

    for i, frac in enumerate([0.0, 0.05, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 0.99]):
        add(f"gltf_truncated_{i}.gltf", text[:int(len(text) * frac)], "invalid glTF JSON")
    for i, t in enumerate(["[]", "1", "null", '"glTF"', "[{}]"]):
        add(f"gltf_not_object_{i}.gltf", t, "root is not a JSON object")
    add("gltf_no_asset.gltf", dumps({k: v for k, v in base.items() if k != "asset"}), "cannot load glTF")

    counts = [5, 4294967295, 4294967296, 4294967297, 2147483648, 9223372036854775807, 18446744073709551615]
    for a in range(3):
        for i, count in enumerate(counts):
            def change(doc, a=a, count=count):
                doc["accessors"][a]["count"] = count
            mutated(f"gltf_count_{a}_{i}.gltf", change)
        mutated(f"gltf_count_{a}_zero.gltf", lambda d, a=a: d["accessors"][a].update(count=0))
        mutated(f"gltf_count_{a}_negative.gltf", lambda d, a=a: d["accessors"][a].update(count=-1), "non-negative integer")
    for v in range(3):
        for i, (off, length) in enumerate([(0, 4096), (100, 48), (2**32, 12), (2**64 - 8, 12), (0, 2**64 - 1), (108, 1)]):
            mutated(f"gltf_view_past_buffer_{v}_{i}.gltf",
                    lambda d, v=v, off=off, length=length: d["bufferViews"][v].update(byteOffset=off, byteLength=length))
    for i, stride in enumerate([-4, -1, -2147483648, 4, 8, 11, 256, 4294967296]):
        mutated(f"gltf_stride_{i}.gltf", lambda d, stride=stride: d["bufferViews"][0].update(byteStride=stride))
    for a in range(3):
        for i, off in enumerate([4, 48, 2**32, 2**63]):
            mutated(f"gltf_accessor_offset_{a}_{i}.gltf", lambda d, a=a, off=off: d["accessors"][a].update(byteOffset=off))
    mutated("gltf_component_type.gltf", lambda d: d["accessors"][0].update(componentType=9999))
    mutated("gltf_element_type.gltf", lambda d: d["accessors"][0].update(type="VEC7"))
    mutated("gltf_int_positions.gltf", lambda d: d["accessors"][0].update(componentType=5123), "VEC3 of FLOAT")
    mutated("gltf_float_indices.gltf", lambda d: d["accessors"][2].update(componentType=5126, count=3))
    mutated("gltf_vec3_indices.gltf", lambda d: d["accessors"][2].update(type="VEC3", count=2), "SCALAR")
    # Sparse accessors are valid; these break their rules (count above the accessor's, indices not increasing).
    mutated("gltf_sparse_count.gltf", lambda d: d["accessors"][0].update(
        sparse={"count": 9, "indices": {"bufferView": 2, "componentType": 5123}, "values": {"bufferView": 0}}), "sparse count")
    mutated("gltf_sparse_order.gltf", lambda d: d["accessors"][0].update(
        sparse={"count": 4, "indices": {"bufferView": 2, "componentType": 5123}, "values": {"bufferView": 0}}), "not increasing")
    mutated("gltf_sparse_negative.gltf", lambda d: d["accessors"][0].update(
        sparse={"count": 1, "indices": {"bufferView": -2, "componentType": 5123}, "values": {"bufferView": 0}}), "non-negative integer")
    # Without a buffer view every element is 0 (valid: tests/corpus/valid/), but a few bytes of JSON may not
    # make the loader allocate hundreds of megabytes of zeros.
    def zeros(d, count):
        del d["accessors"][1]["bufferView"]
        d["accessors"][1]["count"] = count
    mutated("gltf_accessor_no_view_huge.gltf", lambda d: zeros(d, 40000000), "without a buffer view")
    mutated("gltf_buffer_no_uri_used.gltf", lambda d: d["buffers"][0].pop("uri"), "has no uri")
    mutated("gltf_accessor_view_range.gltf", lambda d: d["accessors"][0].update(bufferView=9))
    mutated("gltf_view_buffer_range.gltf", lambda d: d["bufferViews"][0].update(buffer=5))
    mutated("gltf_position_accessor_range.gltf", lambda d: d["meshes"][0]["primitives"][0]["attributes"].update(POSITION=40))
    mutated("gltf_normal_count.gltf", lambda d: d["accessors"][1].update(count=3), "counts differ")

    for slot in range(6):
        for i, value in enumerate([4, 65535]):
            b = bytearray(BIN)
            struct.pack_into("<H", b, IDX_AT + 2 * slot, value)
            mutated(f"gltf_index_range_{slot}_{i}.gltf", lambda d: None, "out of range", binary=bytes(b))
    for comp in range(12):
        b = bytearray(BIN)
        struct.pack_into("<f", b, POS_AT + 4 * comp, [float("nan"), float("inf"), float("-inf")][comp % 3])
        mutated(f"gltf_nonfinite_position_{comp}.gltf", lambda d: None, "NaN or infinite", binary=bytes(b))
    mutated("gltf_indices_not_triangles.gltf", lambda d: d["accessors"][2].update(count=5), "multiple of 3")

    def nodes(extra):
        return lambda d: d["nodes"].extend(extra)
    mutated("gltf_node_self_child.gltf", lambda d: d["nodes"][0].update(children=[0]), "own child")
    mutated("gltf_node_cycle_2.gltf", nodes([{"children": [2]}, {"children": [1]}]), "cycle")
    mutated("gltf_node_cycle_3.gltf", nodes([{"children": [2]}, {"children": [3]}, {"children": [1]}]), "cycle")
    mutated("gltf_node_cycle_100.gltf", nodes([{"children": [2 + i if i < 99 else 1]} for i in range(100)]), "cycle")
    mutated("gltf_node_cycle_root.gltf", lambda d: d["nodes"].append({"children": [0]}) or d["nodes"][0].update(children=[1]), "cycle")
    mutated("gltf_node_two_parents.gltf", nodes([{}, {"children": [1]}, {"children": [1]}]), "more than one parent")
    mutated("gltf_node_child_range.gltf", lambda d: d["nodes"][0].update(children=[5]), "out of range")
    mutated("gltf_node_child_negative.gltf", lambda d: d["nodes"][0].update(children=[-1]), "out of range")
    mutated("gltf_node_child_string.gltf", lambda d: d["nodes"][0].update(children=["1"]), "out of range")
    mutated("gltf_node_children_object.gltf", lambda d: d["nodes"][0].update(children={"a": 1}), "not an array")
    mutated("gltf_node_deep_2000.gltf", nodes([{"children": [2 + i]} if i < 1999 else {"mesh": 0} for i in range(2000)]), "deeper than")
    mutated("gltf_deep_extras.gltf", lambda d: d.update(extras=json.loads("[" * 300 + "]" * 300)), "nested deeper")
    add("gltf_deep_extras_100000.gltf", text[:-1] + ',"extras":' + "[" * 100000 + "]" * 100000 + "}", "nested deeper")
    mutated("gltf_scene_node_range.gltf", lambda d: d["scenes"][0].update(nodes=[7]), "out of range")
    mutated("gltf_scene_range.gltf", lambda d: d.update(scene=3), "out of range")
    mutated("gltf_nonfinite_matrix.gltf", lambda d: d["nodes"][0].update(scale=[1e308, 1e308, 1e308], translation=[1e308, 0, 0],
                                                                       rotation=[0, 0.7071068, 0, 0.7071068]), "NaN or infinite")

    mutated("gltf_mesh_no_primitives.gltf", lambda d: d["meshes"][0].update(primitives=[]), "no triangles")
    mutated("gltf_no_nodes.gltf", lambda d: d.update(nodes=[], scenes=[{"nodes": []}]), "no triangles")
    mutated("gltf_node_no_mesh.gltf", lambda d: d["nodes"][0].pop("mesh"), "no triangles")
    mutated("gltf_no_position.gltf", lambda d: d["meshes"][0]["primitives"][0]["attributes"].pop("POSITION"))
    mutated("gltf_points_only.gltf", lambda d: d["meshes"][0]["primitives"][0].update(mode=0), "no triangles")
    mutated("gltf_mesh_range.gltf", lambda d: d["nodes"][0].update(mesh=4), "out of range")
    mutated("gltf_material_range.gltf", lambda d: d["meshes"][0]["primitives"][0].update(material=9), "out of range")
    mutated("gltf_camera_range.gltf", lambda d: d["nodes"][0].update(camera=2), "out of range")
    mutated("gltf_light_range.gltf", lambda d: d["nodes"][0].update(extensions={"KHR_lights_punctual": {"light": 3}}), "out of range")
    mutated("gltf_spot_cone.gltf", lambda d: d.update(
        extensionsUsed=["KHR_lights_punctual"],
        extensions={"KHR_lights_punctual": {"lights": [{"type": "spot", "spot": {"innerConeAngle": 1.0, "outerConeAngle": 0.5}}]}})
        or d["nodes"][0].update(extensions={"KHR_lights_punctual": {"light": 0}}))
    mutated("gltf_camera_fov.gltf", lambda d: d.update(cameras=[{"type": "perspective", "perspective": {"yfov": 3.5, "znear": 0.1}}])
            or d["nodes"][0].update(camera=0), "field of view")

    for i, (uri, expect) in enumerate([("../quad.bin", "leaves the folder"), ("../../../../etc/passwd", "leaves the folder"),
                                       ("/etc/passwd", "absolute path"), ("sub/../../quad.bin", "leaves the folder"),
                                       ("%2e%2e/quad.bin", "leaves the folder"), ("%2Fetc%2Fpasswd", "absolute path"),
                                       ("file:///etc/passwd", "not supported"), ("http://example.com/x.bin", "not supported"),
                                       ("missing.bin", "not found"), ("", "")]):
        mutated(f"gltf_buffer_uri_{i}.gltf", lambda d, uri=uri: d["buffers"][0].update(uri=uri), expect)
    for i, (uri, expect) in enumerate([("data:application/octet-stream,abcd", "not base64"),
                                       ("data:application/octet-stream;base64,@@@@", ""),
                                       ("data:application/octet-stream;base64," + base64.b64encode(BIN[:50]).decode(), ""),
                                       ("data:;base64,", ""), ("data:application/octet-stream;base64,QUJD", "")]):
        mutated(f"gltf_data_uri_{i}.gltf", lambda d, uri=uri: d["buffers"][0].update(uri=uri), expect)
    mutated("gltf_byte_length_mismatch.gltf", lambda d: d["buffers"][0].update(byteLength=4096))

    def with_image(uri):
        def change(d):
            d["images"] = [{"uri": uri}]
            d["textures"] = [{"source": 0}]
            d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
        return change
    # Images over max_texture_size or outside the folder are refused; images that are missing, remote or
    # undecodable are dropped with a warning (valid files: tests/corpus/valid/).
    for i, (uri, expect) in enumerate([(data_uri(HUGE_PNG, "image/png"), "max_texture_size"),
                                       (data_uri(WIDE_PNG, "image/png"), "max_texture_size"),
                                       (data_uri(HUGE_JPEG, "image/jpeg"), "max_texture_size"),
                                       ("../tex.png", "leaves the folder"), ("/etc/hostname", "absolute path"),
                                       ("huge.png", "max_texture_size")]):
        mutated(f"gltf_image_{i}.gltf", with_image(uri), expect)

    def valid_case(name, change, warning):
        doc = json.loads(text)
        change(doc)
        assert name not in valid, name
        valid[name] = (dumps(doc).encode(), warning)
    for name, uri, warning in [("enormous", data_uri(ENORMOUS_PNG, "image/png"), "cannot be decoded"),
                               ("corrupt", data_uri(CORRUPT_PNG, "image/png"), "cannot be decoded"),
                               ("gif_header_only", data_uri(b"GIF89a", "image/gif"), "cannot be decoded"),
                               ("webp", data_uri(b"RIFF\x1a\x00\x00\x00WEBPVP8L\x0d\x00\x00\x00/\x00\x00\x00\x10\x07\x10\x11\x11\x88\x88\xfe\x07\x00", "image/webp"), "cannot be decoded"),
                               ("missing", "missing.png", "not found"), ("http", "http://example.com/t.png", "scheme 'http'")]:
        valid_case(f"gltf_image_{name}.gltf", with_image(uri), warning)
    valid_case("gltf_texture_webp_only.gltf", lambda d: with_image("t.webp")(d) or d["textures"][0].pop("source") or
               d["textures"][0].update(extensions={"EXT_texture_webp": {"source": 0}}), "only EXT_texture_webp")
    valid_case("gltf_floats_as_integers.gltf", lambda d: [v.update({k: float(x) for k, x in v.items() if isinstance(x, int)})
                                                          for v in d["accessors"] + d["bufferViews"] + d["buffers"]] and None, "")
    valid_case("gltf_accessor_no_view.gltf", lambda d: d["accessors"][1].pop("bufferView"), "no lights")
    valid_case("gltf_sparse.gltf", lambda d: d["accessors"][0].update(
        sparse={"count": 1, "indices": {"bufferView": 2, "componentType": 5123}, "values": {"bufferView": 0}}), "")
    valid_case("gltf_unused_buffer_no_uri.gltf", lambda d: d["buffers"].append({"byteLength": 64}), "buffers[1] has no uri")
    valid_case("gltf_unused_buffer_http.gltf", lambda d: d["buffers"].append({"byteLength": 64, "uri": "https://example.com/b.bin"}),
               "scheme 'https'")
    mutated("gltf_texture_range.gltf", lambda d: d["materials"][0]["pbrMetallicRoughness"].update(baseColorTexture={"index": 4}),
            "missing texture")
    mutated("gltf_image_source_range.gltf", lambda d: d.update(textures=[{"source": 6}]) or
            d["materials"][0]["pbrMetallicRoughness"].update(baseColorTexture={"index": 0}))


def glb_cases():
    doc = gltf_doc(None)
    good = glb(doc, BIN)
    for i, n in enumerate([0, 4, 11, 12, 19, 20, 40, len(good) // 2, len(good) - 12, len(good) - 1]):
        add(f"glb_truncated_{i}.glb", good[:n])
    for i, magic in enumerate([b"gltf", b"GLTF", b"\x00\x00\x00\x00", b"{\"as"]):
        add(f"glb_magic_{i}.glb", magic + good[4:], "wrong magic")
    for i, version in enumerate([0, 1, 3, 0xFFFFFFFF]):
        add(f"glb_version_{i}.glb", glb(doc, BIN, version=version), "version")
    for i, total in enumerate([len(good) + 4, 0xFFFFFFFF]):
        add(f"glb_total_length_{i}.glb", glb(doc, BIN, total=total), "header says")
    for i, jl in enumerate([0, 0xFFFFFFFF, 0xFFFFFFF0, 0x7FFFFFFF, len(good)]):
        add(f"glb_json_length_{i}.glb", glb(doc, BIN, json_len=jl))
    add("glb_json_type.glb", glb(doc, BIN, json_type=0x12345678), "not JSON")
    for i, bl in enumerate([0xFFFFFFFF, 0xFFFFFFF8, len(BIN) + 64]):
        add(f"glb_bin_length_{i}.glb", glb(doc, BIN, bin_len=bl), "BIN chunk runs past")
    add("glb_bin_type.glb", glb(doc, BIN, bin_type=0x1), "not BIN")
    add("glb_bin_short.glb", glb(doc, BIN[:60]))
    bad_json = good[:20] + b"}}" + good[22:]
    add("glb_json_garbage.glb", bad_json, "invalid glTF JSON")
    cyc = gltf_doc(None)
    cyc["nodes"].append({"children": [1]})
    cyc["nodes"][0]["children"] = [1]
    add("glb_node_cycle.glb", glb(cyc, BIN), "")
    nan_bin = bytearray(BIN)
    struct.pack_into("<f", nan_bin, 0, float("nan"))
    add("glb_nonfinite_position.glb", glb(doc, bytes(nan_bin)), "NaN or infinite")


def json_cases():
    text = json.dumps(SCENE_JSON, indent=1)
    for i, frac in enumerate([0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99]):
        add(f"json_truncated_{i}.json", text[:int(len(text) * frac)], "invalid JSON")

    def mutated(name, change, expect=""):
        doc = json.loads(text)
        change(doc)
        add(name, json.dumps(doc), expect)
    mutated("json_unknown_key.json", lambda d: d.update(lihgts=[]), "unknown key")
    mutated("json_unknown_mesh_key.json", lambda d: d["meshes"][0].update(pth="x"), "unknown key")
    mutated("json_unknown_light_key.json", lambda d: d["lights"][0].update(colour=1), "unknown key")
    mutated("json_meshes_object.json", lambda d: d.update(meshes={}), "non-empty array")
    mutated("json_meshes_empty.json", lambda d: d.update(meshes=[]), "non-empty array")
    mutated("json_path_number.json", lambda d: d["meshes"][0].update(path=5), "expected a string")
    mutated("json_path_missing.json", lambda d: d["meshes"][0].pop("path"), "missing 'path'")
    mutated("json_matrix_15.json", lambda d: d["meshes"][0].update(transform={"matrix": [1] * 15}), "16 numbers")
    mutated("json_matrix_projective.json", lambda d: d["meshes"][0].update(
        transform={"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]}), "affine")
    mutated("json_scale_zero.json", lambda d: d["meshes"][0].update(transform={"scale": 0}), "singular")
    mutated("json_scale_huge.json", lambda d: d["meshes"][0].update(transform={"scale": 1e300}), "")
    mutated("json_rotate_zero_axis.json", lambda d: d["meshes"][0].update(transform={"rotate": {"axis": [0, 0, 0], "degrees": 9}}), "axis is zero")
    mutated("json_translate_string.json", lambda d: d["meshes"][0].update(transform={"translate": ["0", 0, 0]}), "expected a number")
    for i, (path, expect) in enumerate([("../quad.obj", "leaves the folder"), ("/etc/passwd", "absolute path"),
                                        ("sub/../../quad.obj", "leaves the folder"), ("shared:../../../etc/passwd", ""),
                                        ("missing.obj", "not found"), ("json_scale_zero.json", "is not an .obj"),
                                        ("obj_nonfinite_0_0.obj", "NaN or infinite"), ("gltf_node_cycle_2.gltf", "cycle"),
                                        ("", "missing 'path'")]):
        mutated(f"json_mesh_path_{i}.json", lambda d, path=path: d["meshes"][0].update(path=path), expect)
    mutated("json_light_type.json", lambda d: d["lights"][0].update(type="laser"), "expected point, spot, sun or quad")
    mutated("json_light_negative.json", lambda d: d["lights"][0].update(intensity=[-1, 1, 1]), "negative")
    mutated("json_light_no_position.json", lambda d: d["lights"][0].pop("position"), "missing 'position'")
    mutated("json_light_position_2.json", lambda d: d["lights"][0].update(position=[0, 0]), "3 numbers")
    mutated("json_spot_cone.json", lambda d: d["lights"].append(
        {"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0], "intensity": 1, "outer_cone_deg": 120}), "outer_cone_deg")
    mutated("json_spot_direction_zero.json", lambda d: d["lights"].append(
        {"type": "spot", "position": [0, 1, 0], "direction": [0, 0, 0], "intensity": 1}), "zero vector")
    mutated("json_quad_parallel.json", lambda d: d["lights"].append(
        {"type": "quad", "corner": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [3, 0, 0], "radiance": 1}), "parallel")
    mutated("json_quad_no_radiance.json", lambda d: d["lights"].append(
        {"type": "quad", "corner": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 1, 0]}), "missing 'radiance'")
    mutated("json_camera_eye_target.json", lambda d: d["cameras"][0].update(target=[0.5, 0.5, 4]), "")
    mutated("json_camera_fov_zero.json", lambda d: d["cameras"][0].update(fov=0), "field of view")
    mutated("json_camera_fov_180.json", lambda d: d["cameras"][0].update(fov=180), "field of view")
    mutated("json_camera_duplicate.json", lambda d: d["cameras"].append(dict(d["cameras"][0])), "duplicate camera")
    mutated("json_camera_up_parallel.json", lambda d: d["cameras"][0].update(up=[0, 0, 1]), "parallel")
    mutated("json_albedo_above_1.json", lambda d: d["materials"]["paint"].update(albedo=1.5), "above 1")
    mutated("json_emission_negative.json", lambda d: d["materials"]["paint"].update(emission=[-1, 0, 0]), "negative")
    mutated("json_material_undefined.json", lambda d: d["meshes"][0].update(material="nope"), "not defined")
    mutated("json_material_unused.json", lambda d: d["materials"].update(nope={"albedo": 0.5}), "no mesh uses")
    mutated("json_material_texture_escape.json", lambda d: d["materials"]["paint"].update(albedo_texture="../tex.png"), "leaves the folder")
    mutated("json_material_texture_huge.json", lambda d: d["materials"]["paint"].update(albedo_texture="huge.png"), "max_texture_size")
    add("json_big_number.json", text.replace('"fov": 45', '"fov": 1e999'))
    add("json_deep_nesting.json", '{"meshes": ' + "[" * 20000 + "]" * 20000 + "}")
    add("json_not_object.json", "[1, 2, 3]", "expected an object")
    add("json_binary.json", b"\xff\xfe\x00\x01" * 16, "invalid JSON")


POINTS_CSV = "# x,y,z,nx,ny,nz,name\n0,0.5,0,0,1,0,floor\n0,1,-0.9,0,0,1,back\n"


def csv_cases():
    """Query-point CSVs (tools/skelgi/points_csv.h), read by `skelgi estimate SCENE --points FILE`."""
    for i, line in enumerate(["0,0.5,0,0,1", "0,0.5", "", "0,0.5,0,0,1,0,a,b", "0;0.5;0;0;1;0"]):
        add(f"csv_fields_{i}.csv", line + "\n" if line else ",\n", "fields")
    for i, token in enumerate(["nan", "inf", "-inf", "1e999", "NaN"]):
        add(f"csv_nonfinite_{i}.csv", f"0,{token},0,0,1,0\n", "")
    for i, token in enumerate(["abc", "1.0.0", "0x1", "--1", "1e", " "]):
        add(f"csv_not_a_number_{i}.csv", f"0,0.5,{token},0,1,0\n", "not a number")
    add("csv_zero_normal.csv", "0,0.5,0,0,0,0\n", "zero length")
    add("csv_empty.csv", "", "no points")
    add("csv_only_comments.csv", "# x,y,z\n\n# nothing\n", "no points")
    add("csv_binary.csv", bytes(range(256)), "binary data")
    add("csv_truncated.csv", POINTS_CSV[:-12], "")


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


def write_with_manifest(files, folder, manifest_path):
    """Writes name -> (bytes, fragment) into folder, and the name -> fragment map as JSON."""
    manifest = {}
    for name, (data, fragment) in sorted(files.items()):
        write(os.path.join(folder, name), data)
        manifest[name] = fragment
    with open(manifest_path, "w", encoding="utf-8") as f:
        json.dump(manifest, f, indent=0, sort_keys=True)
        f.write("\n")


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "corpus"))
    args = p.parse_args()
    out = os.path.normpath(args.out)
    seeds_dir, cases_dir, valid_dir = os.path.join(out, "seeds"), os.path.join(out, "cases"), os.path.join(out, "valid")
    for d in (seeds_dir, cases_dir, valid_dir):
        shutil.rmtree(d, ignore_errors=True)

    seeds = {
        "quad.obj": QUAD_OBJ.encode(), "quad.mtl": QUAD_MTL.encode(), "tex.png": TEX_PNG,
        "quad.gltf": dumps(gltf_doc(data_uri(BIN))).encode(), "quad_external.gltf": dumps(gltf_doc("quad.bin")).encode(),
        "quad.bin": BIN, "quad.glb": glb(gltf_doc(None), BIN), "scene.json": json.dumps(SCENE_JSON, indent=1).encode(),
        "points.csv": POINTS_CSV.encode(),
    }
    for name, data in seeds.items():
        write(os.path.join(seeds_dir, name), data)

    obj_cases()
    gltf_cases()
    glb_cases()
    json_cases()
    csv_cases()
    # Side files: the seeds the JSON cases reference, images the texture cases use.
    sides.update({"quad.obj": QUAD_OBJ.encode(), "quad.mtl": QUAD_MTL.encode(), "tex.png": TEX_PNG, "quad.bin": BIN,
                  "huge.png": HUGE_PNG, "enormous.png": ENORMOUS_PNG, "wide.png": WIDE_PNG, "corrupt.png": CORRUPT_PNG, "huge.jpg": HUGE_JPEG,
                  "not_an_image.png": b"this is not an image\n"})
    for name, data in sides.items():
        assert name not in cases, name
        write(os.path.join(cases_dir, name), data)
    write_with_manifest(cases, cases_dir, os.path.join(out, "manifest.json"))
    write_with_manifest(valid, valid_dir, os.path.join(valid_dir, "valid.json"))
    total = sum(len(d) for d, _ in cases.values())
    print(f"wrote {len(seeds)} seed files, {len(cases)} cases ({total} bytes), {len(sides)} side files and {len(valid)} "
          f"valid files into {out}")


if __name__ == "__main__":
    main()
