#!/usr/bin/env python3
"""Writes the example tasks' mesh files (Wavefront OBJ, metres, z up): surfaces of revolution of a
profile, the way a lathe or a CAD revolve makes a bottle. Run it to regenerate them; the files are
committed so that a task never depends on running this.

  spray_bottle_body.obj   the spray_plant_mesh bottle: a 3.4 cm radius body with a rounded foot
                          and a shoulder narrowing to the 2 cm wide top the trigger head sits on
"""
import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent


def lathe(profile, segments):
    """profile: (radius, z) from the axis at the bottom round to the axis at the top."""
    vertices, first = [], []
    for r, z in profile:
        first.append(len(vertices))
        if r == 0:
            vertices.append((0.0, 0.0, z))
        else:
            for j in range(segments):
                phi = 2 * math.pi * j / segments
                vertices.append((r * math.cos(phi), r * math.sin(phi), z))

    def at(i, j):
        return first[i] if profile[i][0] == 0 else first[i] + j % segments

    faces = []
    for i in range(len(profile) - 1):
        for j in range(segments):
            a, b, c, d = at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)
            if a != b:
                faces.append((a, b, c))
            if c != d:
                faces.append((a, c, d))
    return vertices, faces


def write_obj(path, vertices, faces, comment):
    with open(path, "w") as out:
        out.write(f"# {comment}\n# written by make_meshes.py; metres, z up\n")
        for v in vertices:
            out.write("v %.6f %.6f %.6f\n" % v)
        for f in faces:
            out.write("f %d %d %d\n" % (f[0] + 1, f[1] + 1, f[2] + 1))


def main():
    foot = [(0.030 + 0.004 * math.sin(math.pi / 2 * k / 4), 0.004 * (1 - math.cos(math.pi / 2 * k / 4)))
            for k in range(5)]
    shoulder = [(0.034 - 0.014 * (1 - math.cos(math.pi / 2 * k / 6)), 0.12 + 0.03 * math.sin(math.pi / 2 * k / 6))
                for k in range(7)]
    profile = [(0.0, 0.0)] + foot + [(0.034, 0.06)] + shoulder + [(0.0, 0.15)]
    vertices, faces = lathe(profile, 96)
    write_obj(HERE / "spray_bottle_body.obj", vertices, faces,
              "spray bottle body: radius 3.4 cm, 15 cm tall, rounded foot and shoulder")
    print(f"spray_bottle_body.obj: {len(vertices)} vertices, {len(faces)} triangles")


if __name__ == "__main__":
    main()
