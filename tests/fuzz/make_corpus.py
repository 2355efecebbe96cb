#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz harnesses: tests/fuzz/make_corpus.py tests/fuzz/corpus

Hand-made minimal valid inputs of every format variant and near misses (one field wrong
each). The arena map entry is a 1-in-16 subsample of STWP_SHARED_DATA_DIR's map1 (skipped when
the shared data is absent). The regress_* files are crash inputs kept by hand, not made here.
"""
import os
import struct
import sys
import zlib

root = sys.argv[1]
shared = os.environ.get("STWP_SHARED_DATA_DIR", os.path.join(os.path.dirname(__file__), "../../../shared/data"))
def w(sub, name, data):
    d = os.path.join(root, sub); os.makedirs(d, exist_ok=True)
    if isinstance(data, str): data = data.encode()
    open(os.path.join(d, name), 'wb').write(data)

def png(width, height, color_type, rows, bit_depth=8, plte=None, trns=None):
    def chunk(t, b): return struct.pack('>I', len(b)) + t + b + struct.pack('>I', zlib.crc32(t + b) & 0xffffffff)
    raw = b''.join(b'\0' + r for r in rows)
    out = b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, bit_depth, color_type, 0, 0, 0))
    if plte: out += chunk(b'PLTE', plte)
    if trns: out += chunk(b'tRNS', trns)
    return out + chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b'')

def read_png_rgba(path):
    b = open(path, 'rb').read(); pos = 8; idat = b''
    while pos < len(b):
        n, t = struct.unpack('>I4s', b[pos:pos+8]); body = b[pos+8:pos+8+n]; pos += 12 + n
        if t == b'IHDR': W, H, bd, ct = struct.unpack('>IIBB', body[:10])
        elif t == b'IDAT': idat += body
    assert bd == 8 and ct == 6
    raw = zlib.decompress(idat); bpp = 4; stride = W * bpp; rows = []; prev = bytearray(stride); p = 0
    for y in range(H):
        f = raw[p]; line = bytearray(raw[p+1:p+1+stride]); p += 1 + stride
        for i in range(stride):
            a = line[i-bpp] if i >= bpp else 0; up = prev[i]; c = prev[i-bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + up) & 255
            elif f == 3: line[i] = (line[i] + (a + up) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(up - c), abs(a - c), abs(a + up - 2*c)
                pr = a if pa <= pb and pa <= pc else (up if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(bytes(line)); prev = line
    return W, H, rows

Y = ("image: m.pgm\nresolution: 0.1\norigin: [1.0, -2.0, 0.0]\nnegate: 0\n"
     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
p5 = b"P5\n4 3\n255\n" + bytes(4) + bytes([205]*4) + bytes([254]*4)
w('ros_map', 'trinary_p5', Y.encode() + b'\0' + p5)
w('ros_map', 'scale_p2_comment', Y.replace('negate: 0\n', 'negate: 1\nmode: scale\n').encode() + b'\0' +
  b"P2\n# a comment\n3 2\n15\n0 7 15\n15 7 0\n")
w('ros_map', 'raw_p5_16bit', Y.replace('negate: 0\n', 'negate: false\nmode: raw\n').encode() + b'\0' +
  b"P5 2 2 1000\n" + struct.pack('>4H', 0, 100, 500, 1000))
w('ros_map', 'png_gray_alpha_scale', Y.replace('negate: 0\n', 'negate: 0\nmode: scale\n').encode() + b'\0' +
  png(3, 2, 4, [bytes([0, 255, 128, 0, 254, 255]), bytes([205, 255, 0, 255, 254, 0])]))
w('ros_map', 'png_palette_trns', Y.encode() + b'\0' +
  png(4, 1, 3, [bytes([0x01, 0x23])], bit_depth=4, plte=bytes([0,0,0, 255,255,255, 128,128,128, 10,200,30]), trns=bytes([255, 0])))
w('ros_map', 'png_rgb16', Y.encode() + b'\0' +
  png(2, 2, 2, [bytes(12), bytes([255]*12)], bit_depth=16))
# near misses
w('ros_map', 'bad_yaw', Y.replace('0.0]', '0.5]').encode() + b'\0' + p5)
w('ros_map', 'bad_thresholds', Y.replace('free_thresh: 0.196', 'free_thresh: 0.7').encode() + b'\0' + p5)
w('ros_map', 'bad_unknown_key', (Y + "occupied: 3\n").encode() + b'\0' + p5)
w('ros_map', 'bad_truncated_p5', Y.encode() + b'\0' + p5[:-3])
w('ros_map', 'bad_no_image', Y.encode())
# derived from the arena map: every 16th pixel of map_small.png, as a 8-bit gray P5
real = os.path.join(shared, 'arena/map1/map_small.png')
if os.path.exists(real):
    W, H, rows = read_png_rgba(real)
    step = 16; sw, sh = (W + step - 1) // step, (H + step - 1) // step
    pix = bytearray()
    for y in range(0, H, step):
        r = rows[y]
        for x in range(0, W, step):
            R, G, B, A = r[4*x:4*x+4]; pix.append(round(0.299*R + 0.587*G + 0.114*B))
    w('ros_map', 'arena_map1_subsampled',
      ("image: m.pgm\nresolution: 0.8\norigin: [-6.0, -6.0, 0.0]\noccupied_thresh: 0.65\n"
       "free_thresh: 0.196\nnegate: 0\n").encode() + b'\0' + f"P5\n{sw} {sh}\n255\n".encode() + bytes(pix))

# MovingAI
w('movingai', 'map_small', "type octile\nheight 3\nwidth 5\nmap\n..@T.\nG.S@W\n.....\n")
w('movingai', 'map_crlf', "type octile\r\nheight 2\r\nwidth 2\r\nmap\r\n.@\r\n@.\r\n\r\n")
w('movingai', 'scen_two', "version 1\n0\tm.map\t5\t3\t0\t0\t4\t2\t4.82842712\n"
  "1\tm.map\t5\t3\t1\t2\t3\t0\t3.5\n")
w('movingai', 'scen_version_1_0_blank', "version 1.0\n\n3 other.map 10 10 9 9 0 0 0\n")
w('movingai', 'bad_map_row_width', "type octile\nheight 2\nwidth 3\nmap\n...\n..\n")
w('movingai', 'bad_map_extra_row', "type octile\nheight 1\nwidth 1\nmap\n.\n.\n")
w('movingai', 'bad_map_type', "type hex\nheight 1\nwidth 1\nmap\n.\n")
w('movingai', 'bad_scen_outside', "version 1\n0 m.map 5 3 5 0 4 2 1\n")
w('movingai', 'bad_scen_length', "version 1\n0 m.map 5 3 0 0 4 2 -1e999\n")

# Scenarios
arena = """{
  "scenarios": [
    {
      "scene_name": "obstacle_map_1",
      "repeats": 15,
      "robot": {"start_pos": [0.0, 0.0, 0.0], "goal_pos": [22, 9, 0]},
      "dynamic_obstacles": {
        "dynamic_obs_0": {
          "obstacle_radius": 0.3,
          "linear_velocity": 0.3,
          "start_pos": [4, -3, 0],
          "waypoints": [[-3, 3, 0], [1, 1]],
          "is_waypoint_relative": true,
          "mode": "yoyo",
          "triggers": ["watcher_0"]
        },
        "dynamic_obs_1": {
          "obstacle_radius": 0.25, "linear_velocity": 0.5, "start_pos": [1, 2],
          "waypoints": [[3, 2]], "is_waypoint_relative": false, "mode": "loop"
        }
      },
      "static_obstacles": {
        "static_obs_0": {"shape": "circle", "x": 0, "y": -2.6, "radius": 1},
        "table": {"shape": "polygon", "vertices": [[1, 1], [2, 1], [2, 1.5], [1, 1.5]]}
      },
      "watchers": {"watcher_0": {"pos": [4, -2], "range": 3}}
    },
    {
      "scene_name": "second",
      "robot": {"start_pos": [1, 1], "goal_pos": [2, 2]},
      "dynamic_obstacles": {}
    }
  ]
}
"""
w('scenario', 'arena_two', arena)
stwp = """{
  "format": "stwp-scenario-1",
  "scene_name": "office_20_0.5",
  "map": "builtin:office",
  "seed": 18446744073709551615,
  "repeats": 1,
  "time_limit": 180.0,
  "goal_tolerance": 0.5,
  "robot": {
    "start_pos": [1.0, 1.0, 0.5], "goal_pos": [30.0, 12.0],
    "radius": 0.3, "v_max": 1.0, "a_max": 1.0, "omega_max": 1.0, "alpha_max": 2.0,
    "sensing_range": 3.5, "holonomic": false
  },
  "dynamic_obstacles": {
    "dynamic_obs_0": {
      "obstacle_radius": 0.3, "linear_velocity": 0.5,
      "start_pos": [5.0, 2.0], "waypoints": [[5.0, 8.0]],
      "is_waypoint_relative": false, "mode": "once", "triggers": ["w"]
    }
  },
  "static_obstacles": {"c": {"shape": "circle", "x": 1e-300, "y": -0.0, "radius": 0.1}},
  "watchers": {"w": {"pos": [0.1, 0.2], "range": 1.5}}
}
"""
w('scenario', 'stwp_full', stwp)
w('scenario', 'stwp_minimal', '{"format":"stwp-scenario-1","scene_name":"m","robot":{"start_pos":[0,0],"goal_pos":[1,1]},"dynamic_obstacles":{}}')
w('scenario', 'bad_duplicate_key', arena.replace('"dynamic_obs_1"', '"dynamic_obs_0"'))
w('scenario', 'bad_trigger', arena.replace('["watcher_0"]', '["nobody"]'))
w('scenario', 'bad_nan_string', stwp.replace('"time_limit": 180.0', '"time_limit": "NaN"'))
w('scenario', 'bad_stwp_key_in_arena', arena.replace('"repeats": 15,', '"repeats": 15, "seed": 3,'))
w('scenario', 'bad_zero_area', arena.replace('[2, 1.5], [1, 1.5]', '[3, 1]'))

# Refinement problems (map m.yaml is provided by the harness)
cps = '[[0.5, 0.5], [0.75, 0.5], [1.0, 0.6], [1.25, 0.7], [1.5, 0.75]]'
w('refine_problem', 'minimal', '{"map": "m.yaml", "ts": 0.4, "control_points": %s}' % cps)
w('refine_problem', 'full', """{
  "map": "m.yaml", "ts": 0.25, "seed": 7, "generator": "hand-made",
  "control_points": %s,
  "obstacles": [{"p": [1.0, 1.0], "v": [-0.5, 0.1], "r": 0.2}, {"p": [1.5, 0.2]}],
  "limits": {"v_max": 1.5, "a_max": 0.8},
  "clearance": 0.4,
  "robot_radius": 0.0
}
""" % cps)
w('refine_problem', 'bad_three_points', '{"map": "m.yaml", "ts": 0.4, "control_points": [[0,0],[1,0],[1,1]]}')
w('refine_problem', 'bad_missing_map_file', '{"map": "nowhere.yaml", "ts": 0.4, "control_points": %s}' % cps)
w('refine_problem', 'bad_ts', '{"map": "m.yaml", "ts": -0.4, "control_points": %s}' % cps)
w('refine_problem', 'bad_obstacle', '{"map": "m.yaml", "ts": 0.4, "control_points": %s, "obstacles": [{"p": [1, "x"]}]}' % cps)

# more near misses (one rejection branch each)
w('refine_problem', 'bad_map_type', '{"map": 3, "ts": 0.4, "control_points": %s}' % cps)
w('refine_problem', 'bad_cps_object', '{"map": "m.yaml", "ts": 0.4, "control_points": {"0": [0, 0]}}')
w('refine_problem', 'bad_robot_radius', '{"map": "m.yaml", "ts": 0.4, "control_points": %s, "robot_radius": -0.1}' % cps)
w('refine_problem', 'bad_obstacles_object', '{"map": "m.yaml", "ts": 0.4, "control_points": %s, "obstacles": {"p": [1, 1]}}' % cps)
w('refine_problem', 'bad_limits_array', '{"map": "m.yaml", "ts": 0.4, "control_points": %s, "limits": [1, 1]}' % cps)
w('refine_problem', 'bad_map_not_yaml', '{"map": "m.pgm", "ts": 0.4, "control_points": %s}' % cps)
w('refine_problem', 'bad_root_array', '[{"map": "m.yaml"}]')
w('ros_map', 'bad_zero_size', Y.encode() + b'\0' + b"P5 0 3 255\n")
w('ros_map', 'bad_maxval_zero', Y.encode() + b'\0' + b"P2 1 1 0\n0\n")
w('ros_map', 'bad_pixel_over_maxval', Y.encode() + b'\0' + b"P2 2 1 10\n5 11\n")
w('ros_map', 'bad_p5_no_separator', Y.encode() + b'\0' + b"P5 1 1 255")
w('scenario', 'bad_repeats_zero', arena.replace('"repeats": 15', '"repeats": 0'))
w('scenario', 'bad_seed_negative', stwp.replace('18446744073709551615', '-1'))
w('scenario', 'bad_holonomic_string', stwp.replace('"holonomic": false', '"holonomic": "no"'))
