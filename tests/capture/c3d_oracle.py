"""Second route to the C3D test values: decodes a C3D file with py-c3d (PyPI `c3d`, pinned in
tools/deps/python.txt) and writes what test_c3d_reader compares the C++ reader against.

Usage: c3d_oracle.py FILE.c3d OUT.txt

OUT.txt lines (positions in the file's POINT:UNITS, analog values after offset and scale):
  meta <points> <rate_hz> <frames> <first_frame> <analog_channels> <analog_rate_hz> <force_plates> <units>
  label <index> <name>
  point <frame> <marker> <x> <y> <z>          (a seen point)
  gap <frame> <marker>                        (a point no camera saw)
  analog <channel> <sample> <value>
"""
import sys

import c3d
import numpy as np

# Frames and analog samples sampled for the comparison: a prime stride visits varied phases of the walk.
FRAME_STRIDE = 37
ANALOG_STRIDE = 997


def main(path, out_path):
    with open(path, "rb") as handle:
        reader = c3d.Reader(handle)
        frames = list(reader.read_frames())
        units = reader.get("POINT:UNITS").string_value.strip()
        plates = reader.get("FORCE_PLATFORM:USED").int16_value if reader.get("FORCE_PLATFORM:USED") else 0
        lines = [f"meta {reader.point_used} {reader.point_rate} {len(frames)} {reader.first_frame} "
                 f"{reader.analog_used} {reader.analog_rate} {plates} {units}"]
        lines += [f"label {i} {name.strip()}" for i, name in enumerate(reader.point_labels)]
    for k in list(range(0, len(frames), FRAME_STRIDE)) + [len(frames) - 1]:
        points = frames[k][1]
        for m in range(points.shape[0]):
            if points[m, 3] < 0:
                lines.append(f"gap {k} {m}")
            else:
                lines.append(f"point {k} {m} {float(points[m, 0])!r} {float(points[m, 1])!r} {float(points[m, 2])!r}")
    analog = np.concatenate([f[2] for f in frames], axis=1) if frames and frames[0][2].size else np.zeros((0, 0))
    for c in range(analog.shape[0]):
        for s in range(0, analog.shape[1], ANALOG_STRIDE):
            lines.append(f"analog {c} {s} {float(analog[c, s])!r}")
    with open(out_path, "w") as out:
        out.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
