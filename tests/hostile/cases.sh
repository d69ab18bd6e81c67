# The cases of tests/hostile/run.sh, by class of issue 16 (sourced: expect, check, $S, in/, out/).
# Each line: expect NAME EXIT-CODE STDERR-REGEX [--keep FILE] -- TOOL ARGS...

# A scene variant of in/scene.json: $1 a python expression over `s` (the parsed scene) run before
# writing it to in/$2.
scene_variant() {
  python3 - "$1" "in/$2" <<'EOF'
import json, sys
s = json.load(open("in/scene.json"))
exec(sys.argv[1])
json.dump(s, open(sys.argv[2], "w"), indent=1)
EOF
}

# ---- 1: .nyh georeference values that do not survive float32 or the intersector ------------------
expect nyh.exaggeration_tiny 2 "--exaggeration must be within" -- nytr-heightmap --points in/points.txt --spacing 1 --exaggeration 1e-50 -o out/h.nyh
expect nyh.exaggeration_huge 2 "--exaggeration must be within" -- nytr-heightmap --points in/points.txt --spacing 1 --exaggeration 1e38 -o out/h.nyh
expect nyh.scale_tiny 2 "--scale must be within" -- nytr-heightmap in/tex.png --scale 1e-50 -o out/h.nyh
expect nyh.spacing_subnormal 2 "--spacing must be within" -- nytr-heightmap --points in/points.txt --spacing 5e-324 -o out/h.nyh
printf '0 0 0\n1 0 3e38\n0 1 0\n1 1 0\n' > in/high.txt
expect nyh.heights_near_float_max 3 "in/high.txt:line 2: height" -- nytr-heightmap --points in/high.txt --spacing 1 -o out/h.nyh
printf '0 0 0\n1 0 1e39\n0 1 0\n' > in/z39.txt
expect nyh.points_z_1e39 3 "in/z39.txt:line 2: height" -- nytr-heightmap --points in/z39.txt --spacing 1 -o out/h.nyh
# A hand-edited file: spacing_x_m (the first float64 of the georeference section) set to 5e-324.
python3 - "$bin/nytr-info" <<'EOF'
import re, struct, subprocess, sys
data = open("in/hill.nyh", "rb").read()
info = subprocess.run([sys.argv[1], "-s", "in/hill.nyh"], capture_output=True, text=True).stdout
off = int(re.search(r"georeference \(id \d+\): offset (\d+)", info).group(1))
def patched(value, index):
    d = bytearray(data)
    d[off + 8 * index: off + 8 * index + 8] = struct.pack("<d", value)
    return d
open("in/spacing_subnormal.nyh", "wb").write(patched(5e-324, 0))
open("in/exaggeration_huge.nyh", "wb").write(patched(1e38, 2))
EOF
hm_scene() { scene_variant "s['objects'] = [{'geometry': '$1'}]; s['camera'] = {'position': [2, 2, 20], 'look_at': [2, 2, 0], 'up': [0, 1, 0], 'fov': 60}" "$2"; }
hm_scene spacing_subnormal.nyh hm1.json
hm_scene exaggeration_huge.nyh hm2.json
expect nyh.read_spacing_subnormal 3 "spacing_subnormal.nyh:byte [0-9]+ \(section georeference\)|spacing_subnormal.nyh:.*spacing_x_m" -- nytr-render in/hm1.json -o out/o.exr
expect nyh.read_exaggeration_huge 3 "exaggeration_huge.nyh:.*exaggeration" -- nytr-render in/hm2.json -o out/o.exr
expect nyh.info_spacing_subnormal 3 "spacing_subnormal.nyh:.*spacing_x_m" -- nytr-info in/spacing_subnormal.nyh

# ---- 2: shade trees deeper than the node limit, refused naming the material -----------------------
for t in mix math; do
  python3 - "$t" <<'EOF'
import json, sys
kind = sys.argv[1]
s = json.load(open("in/scene.json"))
nodes = {"n0": {"type": "lambert"} if kind == "mix" else {"type": "uv"}}
for i in range(1, 10000):
    nodes["n%d" % i] = {"type": kind, "a": "n%d" % (i - 1)}
    if kind == "mix":
        nodes["n%d" % i]["b"] = "n0"
if kind == "mix":
    tree = {"nodes": nodes, "output": "n9999"}
else:
    nodes["out"] = {"type": "lambert", "color": "n9999"}
    tree = {"nodes": nodes, "output": "out"}
s["materials"] = {"deep": tree}
s["objects"][0]["material"] = "deep"
json.dump(s, open("in/chain_%s.json" % kind, "w"))
EOF
  for tool in nytr-render nytr-effect; do
    expect "tree.chain_10000_$t.$tool" 3 "in/chain_$t.json:/materials/deep/nodes/n[0-9]+: .*more than 256 nodes deep" -- $tool in/chain_$t.json -o out/o.exr
  done
done

# ---- 5, 7, 8, 14: importers (nytr-mesh); tools/nytr-mesh/mesh_tool_test.cpp has every variant -----
ply_head='ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n'
printf "${ply_head}0\n" > in/face0.ply
expect import.ply_face_of_0_indices 3 "in/face0.ply:line 13: face 0 has 0 vertices" -- nytr-mesh in/face0.ply -o out/o.nyg
printf "${ply_head//property float z\\n/}3 0 1 2\n" > in/noz.ply
expect import.ply_vertices_without_z 3 "in/noz.ply:element 'vertex': vertices have no 'z' coordinate" -- nytr-mesh in/noz.ply -o out/o.nyg
# A polygon of 200000 vertices is refused at once; one of 60000 (a circle) triangulates within the bound.
python3 - <<'EOF'
import math
for n, name in ((200000, "in/face200k.obj"), (60000, "in/face60k.obj")):
    with open(name, "w") as f:
        for i in range(n):
            a = 2 * math.pi * i / n
            f.write("v %.9f %.9f 0\n" % (math.cos(a), math.sin(a)))
        f.write("f " + " ".join(str(i + 1) for i in range(n)) + "\n")
EOF
expect import.obj_face_200000 3 "in/face200k.obj:line 200001: face with 200000 vertices \(at most 65536" -- nytr-mesh in/face200k.obj -o out/o.nyg
expect import.obj_face_60000 0 "" --keep o.nyg -- nytr-mesh -q in/face60k.obj -o out/o.nyg
# A GLB whose JSON chunk claims 4 GB in a 40-byte file: refused before anything is allocated.
python3 - <<'EOF'
import struct
body = b'{"asset":{"version":"2.0"}}    '
data = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(body)) + struct.pack("<I", 0xFFFFFFF0) + b"JSON" + body
open("in/chunk4g.glb", "wb").write(data)
EOF
expect import.glb_chunk_claims_4gb 3 "in/chunk4g.glb:byte 12: chunk 0 claims 4294967280 bytes" -- nytr-mesh in/chunk4g.glb -o out/o.nyg
# glTF: a NaN position, a byteStride below its element.
python3 - <<'EOF'
import json, struct
open("in/tri.bin", "wb").write(struct.pack("<9f", 0, 0, 0, 1, float("nan"), 0, 0, 1, 0))
g = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
     "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
     "buffers": [{"uri": "tri.bin", "byteLength": 36}],
     "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
     "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                    "min": [0, 0, 0], "max": [1, 1, 0]}]}
json.dump(g, open("in/nan.gltf", "w"))
g["bufferViews"][0]["byteStride"] = 8
json.dump(g, open("in/stride.gltf", "w"))
EOF
expect import.gltf_nan_position 3 "in/nan.gltf:JSON /meshes/0/primitives/0/attributes/POSITION: NaN position in element 1" -- nytr-mesh in/nan.gltf -o out/o.nyg
expect import.gltf_byte_stride_small 3 "in/stride.gltf:JSON /bufferViews/0/byteStride: byteStride 8 is smaller than the 12-byte elements" -- nytr-mesh in/stride.gltf -o out/o.nyg
# OBJ/MTL: a reflectance beyond float, a library outside the model's folder, a control character.
printf 'newmtl a\nKd 1e39 0 0\n' > in/k39.mtl
printf 'mtllib k39.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n' > in/k39.obj
expect import.mtl_kd_1e39 3 "in/k39.mtl:line 2: 'Kd': value '1e39' is out of float range" -- nytr-mesh in/k39.obj -o out/o.nyg
printf 'mtllib ../../etc/passwd\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > in/escape.obj
expect import.obj_mtllib_outside 3 "in/escape.obj:line 1: material library '../../etc/passwd' is outside the model's folder" -- nytr-mesh in/escape.obj -o out/o.nyg
printf 'o lamp\001\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > in/ctrl.obj
expect import.obj_control_character 3 "in/ctrl.obj:line 1: 'o': control character at byte 5" -- nytr-mesh in/ctrl.obj -o out/o.nyg

# ---- 3: JSON nesting -----------------------------------------------------------------------------
python3 -c "print('{\"camera\": ' + '[' * 100000 + ']' * 100000 + '}')" > in/deep.json
expect json.deep_scene_100000 3 "in/deep.json:line 1, column 2[0-9]{2}: JSON nested deeper than 256" -- nytr-render in/deep.json -o out/o.exr
expect json.deep_scene_effect 3 "in/deep.json:line 1, column [0-9]+: JSON nested deeper" -- nytr-effect in/deep.json -o out/o.exr
python3 -c "print('{\"a\":' * 300 + '1' + '}' * 300)" > in/deep_objects.json
expect json.deep_objects_300 3 "in/deep_objects.json:line 1, column [0-9]+: JSON nested deeper" -- nytr-render in/deep_objects.json -o out/o.exr
scene_variant "s['materials'] = {'m': {'nodes': {'d': {'type': 'lambert', 'color': 0.5}}, 'output': 'd', 'x': 'DEEP'}}" deep_material.json
python3 -c "import sys; t = open('in/deep_material.json').read(); open('in/deep_material.json', 'w').write(t.replace('\"DEEP\"', '[' * 400 + ']' * 400))"
expect json.deep_material 3 "in/deep_material.json:line [0-9]+, column [0-9]+: JSON nested deeper" -- nytr-render in/deep_material.json -o out/o.exr
python3 -c "print('{\"asset\": {\"version\": \"2.0\"}, \"x\": ' + '[' * 50000 + ']' * 50000 + '}')" > in/deep.gltf
expect json.deep_gltf 3 "in/deep.gltf:.*JSON nested deeper" -- nytr-mesh in/deep.gltf -o out/o.nyg
expect json.deep_set 3 "" -- nytr-render $S -o out/o.exr --set "film.width=$(python3 -c "print('[' * 1000 + ']' * 1000)")"
scene_variant "s['film']['spp'] = 1" num.json
sed -i 's/"spp": 1/"spp": 1e400/' in/num.json
expect json.number_1e400 3 "in/num.json:line [0-9]+, column [0-9]+: number out of range" -- nytr-render in/num.json -o out/o.exr
# Numbers beyond double: the place is the number's (a name spelled like it earlier does not count).
for v in 1e77777 -1e400; do
  scene_variant "s['lights'][0]['name'] = '$v'; s['lights'][0]['intensity'] = 'NUMBER'" "num_$v.json"
  sed -i "s/\"NUMBER\"/$v/" "in/num_$v.json"
  col=$(python3 -c "import sys; t = open('in/num_$v.json').read().split('\n'); l = [i for i, x in enumerate(t) if 'intensity' in x][0]; print(l + 1, t[l].index('$v') + 1)")
  expect "json.number_$v" 3 "in/num_$v.json:line ${col% *}, column ${col#* }: number out of range" -- nytr-render in/num_$v.json -o out/o.exr
  expect "json.number_$v.effect" 3 "in/num_$v.json:line ${col% *}, column ${col#* }: number out of range" -- nytr-effect in/num_$v.json -o out/o.exr
done
expect json.number_set_1e400 3 "in/scene.json:/film/spp: expected an integer" -- nytr-render $S --set film.spp=1e400 -o out/o.exr
printf '{"camera": {"position": [0, 3, 0]' > in/truncated.json
expect json.truncated 3 "in/truncated.json:line 1, column [0-9]+: invalid JSON" -- nytr-render in/truncated.json -o out/o.exr

# ---- 4: --threads bounded in every tool ----------------------------------------------------------
for t in nytr-render nytr-effect nytr-mesh nytr-heightmap nytr-info nytr-idiff; do
  expect "threads.$t.100000" 2 "--threads: Value 100000 not in range 0 to 1024" -- $t --threads 100000
  expect "threads.$t.negative" 2 "--threads" -- $t --threads -1
done
expect threads.render_1024_ok 0 "" --keep o.exr -- nytr-render -q $S --threads 1024 -o out/o.exr --no-preview

# ---- 6: every input a regular file, never blocking ------------------------------------------------
mkfifo in/fifo.json in/fifo.png in/fifo.txt in/fifo.obj in/fifo.nyg in/fifo.exr
mkdir -p in/dir.json
for t in nytr-render nytr-effect; do
  expect "input.$t.fifo" 3 "in/fifo.json: is a FIFO \(named pipe\), not a regular file" -- $t in/fifo.json -o out/o.exr
  expect "input.$t.directory" 3 "in/dir.json: is a directory, not a regular file" -- $t in/dir.json -o out/o.exr
done
ln -sf /dev/zero in/zero.json
expect input.render.dev_zero 3 "in/zero.json: is a character device, not a regular file" -- nytr-render in/zero.json -o out/o.exr
ln -sf /dev/zero in/zero.png
texture_scene in/fifo.png > in/tex_fifo.json
texture_scene in/zero.png > in/tex_zero.json
texture_scene in/dir.json > in/tex_dir.json
expect input.texture_fifo 3 "in/tex_fifo.json:/materials/m/nodes/t.*FIFO" -- nytr-render in/tex_fifo.json -o out/o.exr
expect input.texture_dev_zero 3 "in/tex_zero.json:/materials/m/nodes/t.*not a regular file" -- nytr-render in/tex_zero.json -o out/o.exr
expect input.texture_directory 3 "in/tex_dir.json:/materials/m/nodes/t.*directory" -- nytr-render in/tex_dir.json -o out/o.exr
scene_variant "s['lights'] = [{'type': 'environment', 'file': 'fifo.exr'}]" env_fifo.json
scene_variant "s['lights'] = [{'type': 'environment', 'file': 'zero.png'}]" env_zero.json
expect input.environment_fifo 3 "in/env_fifo.json:/lights/0/file.*FIFO" -- nytr-render in/env_fifo.json -o out/o.exr
expect input.environment_dev_zero 3 "in/env_zero.json:/lights/0/file.*not a regular file" -- nytr-render in/env_zero.json -o out/o.exr
expect input.points_fifo 3 "in/fifo.txt: is a FIFO" -- nytr-heightmap --points in/fifo.txt --spacing 1 -o out/h.nyh
expect input.points_dev_zero 3 "/dev/zero: is a character device" -- nytr-heightmap --points /dev/zero --spacing 1 -o out/h.nyh
expect input.heightmap_fifo 3 "in/fifo.png: is a FIFO" -- nytr-heightmap in/fifo.png -o out/h.nyh
expect input.heightmap_directory 3 "in/dir.json: is a directory" -- nytr-heightmap in/dir.json -o out/h.nyh
expect input.mesh_fifo 3 "in/fifo.obj: (is a FIFO|not a regular file)" -- nytr-mesh in/fifo.obj -o out/o.nyg
expect input.mesh_dev_zero 3 "/dev/zero: is a character device|/dev/zero:.*not a regular file" -- nytr-mesh /dev/zero -o out/o.nyg
expect input.info_fifo 3 "in/fifo.nyg: is a FIFO" -- nytr-info in/fifo.nyg
expect input.info_directory 3 "in/dir.json: is a directory" -- nytr-info in/dir.json
expect input.idiff_fifo 3 "in/fifo.exr: is a FIFO" -- nytr-idiff in/fifo.exr in/frame.exr
scene_variant "s['objects'] = [{'geometry': 'fifo.nyg'}]" geo_fifo.json
expect input.geometry_fifo 3 "in/geo_fifo.json:/objects/0/geometry: .*in/fifo.nyg.*(is a FIFO|not a regular file)" -- nytr-render in/geo_fifo.json -o out/o.exr
expect input.physical_fifo 3 "in/fifo.exr: is a FIFO" -- nytr-effect $S --physical in/fifo.exr -o out/o.exr
# Frame headers that claim more than the file holds: bounded before OpenEXR allocates for them (a
# mutated header made it allocate 1.5 GB and read for minutes). Variants of in/frame.exr.
python3 - <<'EOF'
import struct
data = open("in/frame.exr", "rb").read()
def attribute(name):  # offset of the size field of the attribute `name`
    at = data.index(name.encode() + b"\0")
    return data.index(b"\0", at + len(name) + 1) + 1
def patched(name, fmt, *values, extra=0):
    d = bytearray(data)
    struct.pack_into(fmt, d, attribute(name) + 4 + extra, *values)
    return d
open("in/frame_tall.exr", "wb").write(patched("dataWindow", "<4i", 0, 0, 7, (1 << 27) - 1))
open("in/frame_wide.exr", "wb").write(patched("dataWindow", "<4i", -(1 << 30), 0, (1 << 30), 7))
d = patched("dataWindow", "<4i", 0, 0, 8191, 8191)
d[attribute("compression") + 4] = 3  # ZIP
open("in/frame_zip_8192.exr", "wb").write(d)
open("in/frame_attribute_size.exr", "wb").write(patched("channels", "<i", 0x7FFFFFF0, extra=-4))
# A preview attribute of 65535 x 65535 pixels in 8 bytes, before the end of the header.
first = attribute("channels") - len(b"channels\0chlist\0")
preview = b"preview\0preview\0" + struct.pack("<iII", 8, 65535, 65535)
open("in/frame_preview.exr", "wb").write(data[:first] + preview + data[first:])
EOF
for f in frame_tall frame_wide frame_zip_8192; do
  expect "frame.$f.effect" 3 "in/$f.exr: a data window of [0-9]+x[0-9]+ pixels .*needs" -- nytr-effect $S --physical in/$f.exr -o out/o.exr
  expect "frame.$f.idiff" 3 "in/$f.exr: a data window of [0-9]+x[0-9]+ pixels .*needs" -- nytr-idiff in/$f.exr in/frame.exr
done
expect frame.attribute_size 3 "in/frame_attribute_size.exr:byte [0-9]+: attribute 'channels' claims 2147483632 bytes" -- nytr-effect $S --physical in/frame_attribute_size.exr -o out/o.exr
expect frame.preview_huge 3 "in/frame_preview.exr:byte [0-9]+: attribute 'preview': a preview of 65535x65535 pixels in 8 bytes" -- nytr-idiff in/frame_preview.exr in/frame.exr
truncate -s 300M in/huge.json
expect input.scene_over_size_cap 3 "in/huge.json: is 314572800 bytes, more than the limit" -- nytr-render in/huge.json -o out/o.exr
rm -f in/huge.json

# ---- 9: the EXR writer's memory follows the pixel count, not the width ----------------------------
peak_kib() {  # peak RSS of a good render of WxH
  /usr/bin/time -f "%M" -o "$W/rss" "$bin/nytr-render" -q $S --size "$1" --no-preview -o out/m.exr 2> /dev/null
  local rc=$?
  rm -f out/m.exr
  [[ $rc == 0 ]] && cat "$W/rss" || echo 0
}
if selected exr.wide_memory; then
  square=$(peak_kib 256x256) wide=$(peak_kib 65536x1)
  echo "     exr memory: 256x256 ${square} KiB, 65536x1 ${wide} KiB"
  check exr.wide_memory "65536x1 peaked at ${wide} KiB against ${square} KiB for 256x256 (more than 3x)" \
    test "$square" -gt 0 -a "$wide" -gt 0 -a "$wide" -le $((3 * square))
fi

# ---- 10: an output that is an input is refused ----------------------------------------------------
cp in/tex.png in/dem.nyh
ln -f in/dem.nyh in/dem_link.nyh
ln -sf dem.nyh in/dem_sym.nyh
expect same.heightmap_same_file 2 "output 'in/dem.nyh' is the input 'in/dem.nyh'" -- nytr-heightmap in/dem.nyh -o in/dem.nyh
expect same.heightmap_hard_link 2 "is the input 'in/dem.nyh' \(the same file through a link\)" -- nytr-heightmap in/dem.nyh -o in/dem_link.nyh
expect same.heightmap_symlink 2 "is the input 'in/dem.nyh' \(the same file through a link\)" -- nytr-heightmap in/dem.nyh -o in/dem_sym.nyh
expect same.heightmap_extension 2 "-o 'in/tex.png': the output must be a .nyh file" -- nytr-heightmap in/tex.png -o in/tex.png
expect same.points_extension 2 "the output must be a .nyh file" -- nytr-heightmap --points in/points.txt --spacing 1 -o in/points.txt
ln -f in/frame.exr in/frame_link.exr
ln -sf frame.exr in/frame_sym.exr
expect same.effect_physical 2 "output 'in/frame.exr' is the input 'in/frame.exr'" -- nytr-effect $S --physical in/frame.exr -o in/frame.exr
expect same.effect_hard_link 2 "through a link" -- nytr-effect $S --physical in/frame.exr -o in/frame_link.exr
expect same.effect_symlink 2 "through a link" -- nytr-effect $S --physical in/frame_sym.exr -o in/frame.exr
expect same.effect_extension 2 "-o 'out/o.png': the output must be a .exr file" -- nytr-effect $S -o out/o.png
expect same.render_scene 2 "the output must be a .exr file" -- nytr-render $S -o $S
expect same.render_preview_is_input 2 "output 'in/tex.png' is the input" -- nytr-render in/textured.json -o in/tex.exr

# ---- 11: finite, non-negative light; NaN in a cached frame ----------------------------------------
# The path-C frame with one NaN in its red channel. Path-C frames are uncompressed scanline
# images: the header's channel list gives each channel's place in a row, the offset table the rows.
HOSTILE_DIR="$here" python3 - <<'EOF'
import os, struct, sys
sys.path.insert(0, os.environ["HOSTILE_DIR"])
from exr_values import read_header
data = bytearray(open("in/frame.exr", "rb").read())
assert struct.unpack_from("<I", data, 0)[0] == 20000630
flags = data[5]
assert not (flags & 0x12), "a single-part scanline frame is expected"
pos, channels, box, compression = read_header(data)
assert compression == 0, "an uncompressed frame is expected"
width = box[2] - box[0] + 1
first_row = struct.unpack_from("<Q", data, pos)[0]  # offset table: one row per chunk
offset = first_row + 8  # y, byte count
for name, pixel_type in channels:  # stored in name order
    if name == "R" and pixel_type == 2:
        break
    offset += width * (2 if pixel_type == 1 else 4)
struct.pack_into("<I", data, offset, 0x7fc00000)
open("in/frame_nan.exr", "wb").write(data)
EOF
expect light.nan_in_cached_frame 3 "in/frame_nan.exr:pixel \(0, 0\): R G B A are not finite" -- nytr-effect $S --physical in/frame_nan.exr -o out/o.exr
# Effect nodes fed hostile values: a -10 texture into multiply, screen of 1e38. The effected image
# stays finite (nytr-idiff of the image with itself gives no nan or inf) and the run succeeds.
effect_scene() {  # NAME NODE COLOR
  scene_variant "s['materials'] = {'m': {'nodes': {'d': {'type': 'lambert'}, 't': {'type': 'constant', 'value': $3}, 'e': {'type': '$2', 'input': 'd', 'color': 't'}}, 'output': 'e'}}; s['objects'][0]['material'] = 'm'" "$1"
}
finite_image() {  # SCENE: nytr-effect writes out/f.exr; true if every channel compares finite with itself
  "$bin/nytr-effect" -q "$1" -o out/f.exr --no-preview 2> err || return 1
  "$bin/nytr-idiff" --channels R,G,B out/f.exr out/f.exr > stdout 2>> err || return 1
  local r=0
  grep -Eiq "nan|inf" stdout && r=1
  rm -f out/f.exr
  return $r
}
effect_scene fx_negative.json multiply -10
effect_scene fx_screen_huge.json screen 1e38
effect_scene fx_screen_negative.json screen -1e38
expect light.effect_multiply_negative 0 "" --keep f.exr -- nytr-effect -q in/fx_negative.json -o out/f.exr --no-preview
expect light.effect_screen_huge 0 "" --keep f.exr -- nytr-effect -q in/fx_screen_huge.json -o out/f.exr --no-preview
check light.effect_multiply_negative_finite "the effected image holds nan or inf" finite_image in/fx_negative.json
check light.effect_screen_huge_finite "the effected image holds nan or inf" finite_image in/fx_screen_huge.json
check light.effect_screen_negative_finite "the effected image holds nan or inf" finite_image in/fx_screen_negative.json

# Image textures with negative and non-finite texels (-10, NaN, +Inf, -Inf in a float EXR): set to 0
# when the texture is read, with one warning that counts them; the images stay finite and >= 0.
python3 - <<'EOF'
import struct
# A 4x4 RGB float EXR, uncompressed, written by hand (the tools write no such texture).
w = h = 4
values = [0.5] * (w * h)
values[0], values[5], values[10], values[15] = -10.0, float("nan"), float("inf"), float("-inf")
def attr(name, typ, data):
    return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", len(data)) + data
chl = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in "BGR") + b"\0"
header = struct.pack("<ii", 20000630, 2)
header += attr("channels", "chlist", chl) + attr("compression", "compression", b"\0")
header += attr("dataWindow", "box2i", struct.pack("<4i", 0, 0, w - 1, h - 1))
header += attr("displayWindow", "box2i", struct.pack("<4i", 0, 0, w - 1, h - 1))
header += attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1))
header += attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0))
header += attr("screenWindowWidth", "float", struct.pack("<f", 1)) + b"\0"
rows = [struct.pack("<ii", y, 12 * w) + b"".join(struct.pack("<f", values[y * w + x]) for c in range(3) for x in range(w))
        for y in range(h)]
table, at = b"", len(header) + 8 * h
for r in rows:
    table += struct.pack("<Q", at)
    at += len(r)
open("in/bad_texels.exr", "wb").write(header + table + b"".join(rows))
EOF
texture_scene in/bad_texels.exr > in/tex_bad_texels.json
expect light.texture_bad_texels 0 "tex_bad_texels.json:/materials/m/nodes/t/file: texture '.*bad_texels.exr': 4 of 16 texels are negative or not finite; set to 0" --keep o.exr -- nytr-render in/tex_bad_texels.json -o out/o.exr --no-preview
follow light.texture_bad_texels_one_warning "not exactly one warning" test "$(grep -c "warning" err)" -eq 1
texture_images_finite() {  # TOOL ARGS...: the tool's image of in/tex_bad_texels.json is finite and >= 0
  "$bin/$1" -q in/tex_bad_texels.json -o out/f.exr --no-preview "${@:2}" 2> err || return 1
  python3 "$here/exr_values.py" out/f.exr R G B > stdout 2>> err
  local r=$?
  rm -f out/f.exr out/f.exr.nyfx
  [[ $r == 0 ]] || return 1
  grep -Eq "^min [0-9][^ ]* max [0-9][^ ]* nonfinite 0$" stdout || { cat stdout >> err; return 1; }
}
check light.texture_bad_texels_render_finite "the render holds nan, inf or negative values" texture_images_finite nytr-render --set film.effect_channels=true
check light.texture_bad_texels_effect_finite "the effected image holds nan, inf or negative values" texture_images_finite nytr-effect

# ---- 12: an unreadable texture is an input error, quietly ----------------------------------------
texture_scene in/truncated.png > in/tex_truncated.json
expect texture.truncated_png 3 "in/tex_truncated.json:/materials/m/nodes/t.*truncated.png" -- nytr-render -q in/tex_truncated.json -o out/o.exr
follow texture.truncated_png_one_line "stderr under -q has more than the error line" test "$(wc -l < err)" -le 1
printf 'not a png at all' > in/garbage.png
texture_scene in/garbage.png > in/tex_garbage.json
expect texture.garbage_png 3 "in/tex_garbage.json:/materials/m/nodes/t.*garbage.png" -- nytr-render -q in/tex_garbage.json -o out/o.exr
texture_scene in/missing.png > in/tex_missing.json
expect texture.missing 3 "in/tex_missing.json:/materials/m/nodes/t.*missing.png" -- nytr-render -q in/tex_missing.json -o out/o.exr
expect texture.truncated_effect 3 "in/tex_truncated.json:/materials/m/nodes/t" -- nytr-effect -q in/tex_truncated.json -o out/o.exr
# The same as environment maps, through --env and as an environment light's file: refused, on one line.
head -c 3000 in/frame.exr > in/truncated.exr
printf 'not an exr at all' > in/garbage.exr
for f in truncated.png truncated.exr garbage.png garbage.exr; do
  for t in nytr-render nytr-effect; do
    [[ $f == *.png ]] && continue  # --env takes .exr and .hdr (a usage error otherwise)
    expect "texture.env_flag_$f.$t" 3 "in/$f" -- $t -q $S --env in/$f -o out/o.exr
    follow "texture.env_flag_$f.$t.one_line" "stderr under -q has more than the error line" test "$(wc -l < err)" -le 1
  done
  scene_variant "s['lights'] = [{'type': 'environment', 'file': '$f'}]" "env_$f.json"
  expect "texture.env_light_$f" 3 "in/env_$f.json:/lights/0/file.*$f" -- nytr-render -q "in/env_$f.json" -o out/o.exr
  follow "texture.env_light_$f.one_line" "stderr under -q has more than the error line" test "$(wc -l < err)" -le 1
done

# ---- 13: validation before the first ray ---------------------------------------------------------
scene_variant "s['materials'] = {'m': {'nodes': {'d': {'type': 'lambert'}, 'p': {'type': 'posterize', 'input': 'd', 'levels': 9999}}, 'output': 'p'}}; s['objects'][0]['material'] = 'm'; s['film']['width'] = 4096; s['film']['height'] = 4096; s['film']['spp'] = 64" bad_effect.json
expect validate.effect_node_before_render 3 "in/bad_effect.json:/materials/m/nodes/p" -- nytr-render in/bad_effect.json -o out/o.exr
scene_variant "s['light_groups'] = {('g%d' % i): [] for i in range(4096)}" groups4096.json
expect validate.light_groups_4096 3 "in/groups4096.json:/light_groups: 4096 light groups; at most 4095" -- nytr-render in/groups4096.json -o out/o.exr
scene_variant "s['light_groups'] = {('g%d' % i): [] for i in range(4095)}; s['film']['width'] = 2; s['film']['height'] = 2" groups4095.json

# ---- 15: sizes and numbers parsed without overflow -----------------------------------------------
for t in nytr-render nytr-effect; do
  for size in 4294967328x32 32x4294967328 99999999999999999999x1 0x8 8x0 -8x8 8x8x 8 x8 65537x1 "8 x8" 8x+8; do
    expect "size.$t.$size" 2 "--size expects WxH with whole numbers from 1 to 65536, got '${size//+/\\+}'" -- $t $S --size "$size" -o out/o.exr
  done
done
expect size.spp_overflow 2 "--spp" -- nytr-render $S --spp 99999999999999999999 -o out/o.exr
expect size.tile_overflow 2 "--tile-size" -- nytr-render $S --tile-size 4294967304 -o out/o.exr
expect size.seed_overflow 2 "--seed" -- nytr-render $S --seed 99999999999999999999 -o out/o.exr
for v in 1e39,0,0 nan,0,0 inf,0,0 1,2 1,2,3,4 "1, 2,3" 1,,3; do
  expect "number.camera_pos.$v" 2 "--camera-pos expects 3 comma-separated finite numbers" -- nytr-render $S --camera-pos "$v" -o out/o.exr
done
expect number.fov_huge 2 "--fov must be within" -- nytr-render $S --fov 1e39 -o out/o.exr

# ---- 16: light groups ----------------------------------------------------------------------------
scene_variant "s['light_groups'] = {'a': ['key'], 'b': ['key']}" group_twice.json
expect groups.light_in_two_groups 3 "in/group_twice.json:/light_groups/b/0: 'key' is already in light group 'a'" -- nytr-render in/group_twice.json -o out/o.exr
scene_variant "s['lights'].append(dict(s['lights'][0]))" same_name.json
expect groups.two_lights_one_name 3 "in/same_name.json:/lights/1/name: light name 'key' is also the name of /lights/0" -- nytr-render in/same_name.json -o out/o.exr
scene_variant "s['light_groups'] = {'a': ['key', 'nobody']}" unknown_member.json
expect groups.unknown_member 3 "in/unknown_member.json:/light_groups/a/1: 'nobody' is no light and no object" -- nytr-render in/unknown_member.json -o out/o.exr
scene_variant "s['light_groups'] = {'a.b': ['key']}" dotted.json
expect groups.dotted_name 3 "in/dotted.json:/light_groups/a.b: light-group name 'a.b'" -- nytr-render in/dotted.json -o out/o.exr

# ---- 17: exit codes and messages -----------------------------------------------------------------
expect codes.directory_scene 3 "in/dir.json: is a directory" -- nytr-render in/dir.json -o out/o.exr
expect codes.missing_scene 3 "in/missing.json: no such file" -- nytr-render in/missing.json -o out/o.exr
expect codes.idiff_fail_nan 2 "--fail" -- nytr-idiff --fail nan in/frame.exr in/frame.exr
expect codes.idiff_fail_negative 2 "--fail" -- nytr-idiff --fail -1 in/frame.exr in/frame.exr
expect codes.unwritable_output 4 "/proc/o.exr" -- nytr-render $S -o /proc/o.exr

# ---- 18: signals: temporaries removed, SIGTERM honoured, crash leftovers cleaned -------------------
scene_variant "s['film']['width'] = 1024; s['film']['height'] = 1024; s['film']['spp'] = 256" slow.json
signal_case() {  # NAME SIGNALS... : start a slow render, send each signal 0.6 s apart, check nothing is left
  local n="$1"
  shift
  name="signal.$n"
  selected "$name" || return 0
  "$bin/nytr-render" in/slow.json -o out/s.exr --threads 1 2> err &
  local pid=$!
  # Signal once the render runs (its progress says "rendering"), not while the scene still loads.
  local waited=0
  while ! grep -q "rendering" err 2> /dev/null && kill -0 $pid 2> /dev/null && [[ $waited -lt 300 ]]; do
    sleep 0.1
    waited=$((waited + 1))
  done
  sleep 0.3
  for s in "$@"; do kill -s "$s" $pid 2> /dev/null; sleep 0.6; done
  waited=0
  while kill -0 $pid 2> /dev/null && [[ $waited -lt 200 ]]; do sleep 0.1; waited=$((waited + 1)); done
  kill -s KILL $pid 2> /dev/null
  wait $pid 2> /dev/null
  local tmp
  tmp="$(find "$W" -name '.nytr-*' | tr '\n' ' ')"
  if [[ -n "$tmp" ]]; then fail_case "temporaries left: $tmp"; find "$W" -name '.nytr-*' -delete; rm -rf out/*; return; fi
  if [[ -e out/s.exr ]]; then fail_case "out/s.exr was written"; return; fi
  # One SIGINT/SIGTERM stops the render and keeps the tiles so far (DESIGN.md section 7).
  if [[ $# == 1 && "$1" != HUP && ! -s out/s.partial.exr ]]; then fail_case "no partial file after one $1"; return; fi
  rm -rf out/*
  echo "ok   $name"
  pass=$((pass + 1))
}
signal_case int_twice INT INT
signal_case term_twice TERM TERM
signal_case hup HUP
signal_case term_once TERM
# SIGTERM and SIGINT while the final EXR is written (sent as soon as the output's temporary holds
# data, polled every 10 ms): the run fails, its temporary is removed, and the output's previous
# file under the target name is untouched.
scene_variant "s['film']['width'] = 1024; s['film']['height'] = 1024; s['film']['spp'] = 1" big.json
for sig in TERM INT; do
  name="signal.${sig,,}_while_writing_exr"
  selected "$name" || continue
  printf 'the previous render\n' > out/w.exr
  "$bin/nytr-render" -q in/big.json -o out/w.exr --no-preview 2> err &
  pid=$!
  seen=0
  for _ in $(seq 1 $((limit_s * 100))); do
    if [[ -n "$(find out -name '.nytr-*w.exr' -size +0 2> /dev/null | head -1)" ]]; then
      seen=1
      kill -s "$sig" $pid
      break
    fi
    kill -0 $pid 2> /dev/null || break
    sleep 0.01
  done
  timeout "$limit_s" tail --pid=$pid -f /dev/null
  kill -s KILL $pid 2> /dev/null
  wait $pid
  rc=$?
  if [[ $seen == 0 ]]; then
    fail_case "the output's temporary was never seen with data (exit $rc)"
    continue
  fi
  left="$(find "$W" -name '.nytr-*' | tr '\n' ' ')"
  others="$(cd out && find . -mindepth 1 ! -name w.exr | tr '\n' ' ')"
  check "$name" "exit $rc, temporaries: '$left', out/w.exr: '$(head -c 40 out/w.exr)', also in out/: '$others'" \
    test "$rc" != 0 -a -z "$left" -a "$(cat out/w.exr)" = "the previous render" -a -z "$others"
  rm -rf out/* out/.[!.]* 2> /dev/null
done
# A crash (SIGKILL: no handler runs) leaves the probe temporaries; the next run in that directory
# removes them (their process no longer runs).
if selected signal.kill_leftovers_cleaned; then
  "$bin/nytr-render" -q in/slow.json -o out/s.exr --threads 1 2> /dev/null &
  pid=$!
  sleep 1.0
  kill -s KILL $pid
  wait $pid 2> /dev/null
  left=$(find out -name '.nytr-*' | wc -l)
  "$bin/nytr-render" -q $S -o out/next.exr --no-preview 2> err
  after=$(find out -name '.nytr-*' | wc -l)
  check signal.kill_leftovers_cleaned "crash left $left temporaries, $after after the next run" test "$left" -gt 0 -a "$after" -eq 0
  rm -rf out/*
fi

# ---- 19: temporaries within NAME_MAX -------------------------------------------------------------
long="$(printf 'n%.0s' $(seq 1 245)).exr"  # 249 bytes
expect names.output_249_bytes 0 "" --keep "$long" -- nytr-render -q $S -o "out/$long" --no-preview
long255="$(printf 'n%.0s' $(seq 1 251)).exr"  # 255 bytes, NAME_MAX
expect names.output_255_bytes 0 "" --keep "$long255" -- nytr-render -q $S -o "out/$long255" --no-preview
long256="$(printf 'n%.0s' $(seq 1 252)).exr"
expect names.output_256_bytes 4 "longer than NAME_MAX" -- nytr-render -q $S -o "out/$long256" --no-preview

# ---- 20: --set where the README says -------------------------------------------------------------
expect set.render 0 "" --keep s.exr -- nytr-render -q $S --set film.width=4 -o out/s.exr --no-preview
expect set.effect 0 "" --keep s.exr -- nytr-effect -q $S --set film.width=4 -o out/s.exr --no-preview
for t in nytr-mesh nytr-heightmap nytr-info nytr-idiff; do
  case $t in
    nytr-mesh) args=(in/quad.obj -o out/o.nyg) ;;
    nytr-heightmap) args=(--points in/points.txt --spacing 1 -o out/h.nyh) ;;
    nytr-info) args=(in/hill.nyh) ;;
    nytr-idiff) args=(in/frame.exr in/frame.exr) ;;
  esac
  expect "set.$t.refused" 2 "--set" -- $t --set a=1 "${args[@]}"
done
check set.readme "README.md does not say which tools take --set" grep -q "nytr-render and nytr-effect, also take .--set" "$root/README.md"

# ---- 17 (continued): messages that say what is wrong ----------------------------------------------
expect codes.quick_fov_0 2 "--fov must be within \[0.001, 179\] degrees" -- nytr-render in/plane.nyg --fov 0 -o out/o.exr
expect codes.quick_fov_200 2 "--fov must be within" -- nytr-render in/plane.nyg --fov 200 -o out/o.exr
expect codes.camera_far_away 3 "in/plane.nyg:/camera/position: coordinates beyond ±1e18" -- nytr-render in/plane.nyg --camera-pos 1e38,0,0 --camera-look 0,0,0 -o out/o.exr
scene_variant "s['camera']['look_at'] = [1e38, 0, 0]" far.json
expect codes.scene_camera_far_away 3 "in/far.json:/camera/look_at: coordinates beyond" -- nytr-render in/far.json -o out/o.exr
scene_variant "s['integrator'] = {'type': 'nonsense'}" integrator.json
expect codes.scene_integrator_unknown 3 "in/integrator.json:/integrator/type: unknown integrator 'nonsense'" -- nytr-render in/integrator.json -o out/o.exr
expect codes.flag_integrator_unknown 2 "unknown integrator 'nonsense'" -- nytr-render $S --integrator nonsense -o out/o.exr
scene_variant "s['integrator'] = {'type': 'sppm', 'alpha': 1}" sppm_alpha.json
expect codes.scene_sppm_alpha 3 "in/sppm_alpha.json:/integrator/alpha: expected a number between 0 and 1" -- nytr-render in/sppm_alpha.json -o out/o.exr

# ---- 18 (continued): Ctrl-C on nytr-mesh while it writes ------------------------------------------
# SIGINT as soon as the temporary appears (polled every 10 ms): it is removed, nothing is written.
if selected signal.mesh_int_while_writing; then
  python3 - <<'PYEOF' > in/grid.obj
n = 300
for y in range(n + 1):
    for x in range(n + 1):
        print("v %d %d %d" % (x, y, (x * y) % 7))
for y in range(n):
    for x in range(n):
        a = y * (n + 1) + x + 1
        print("f %d %d %d %d" % (a, a + 1, a + n + 2, a + n + 1))
PYEOF
  "$bin/nytr-mesh" -q in/grid.obj -o out/grid.nyg 2> err &
  pid=$!
  seen=0
  for _ in $(seq 1 1000); do
    if compgen -G "out/.nytr-*" > /dev/null; then seen=1; kill -s INT $pid; break; fi
    kill -0 $pid 2> /dev/null || break
    sleep 0.01
  done
  wait $pid
  rc=$?
  name=signal.mesh_int_while_writing
  if [[ $seen == 0 ]]; then
    echo "skip $name (nytr-mesh finished before its temporary was seen)"
    rm -rf out/*
  else
    left="$(find out -mindepth 1 | tr '\n' ' ')"
    check signal.mesh_int_while_writing "exit $rc (expected 130: killed by SIGINT), left: $left" test "$rc" = 130 -a -z "$left"
    rm -rf out/*
  fi
fi
