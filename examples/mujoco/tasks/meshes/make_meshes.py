#!/usr/bin/env python3
"""Writes the example tasks' mesh files (Wavefront OBJ, metres, z up): lofts of a closed convex
outline along a profile, the way a lathe or a CAD revolve makes a bottle (the outline a circle) or
a CAD loft makes a flat one (the outline a rounded rectangle). Run it to regenerate them; the files
are committed so that a task never depends on running this.

  spray_bottle_body.obj   the spray_plant_mesh bottle: a 3.4 cm radius body with a rounded foot
                          and a shoulder narrowing to the 2 cm wide top the trigger head sits on
  flat_pump_bottle.obj    the held-out sanitize_hands bottle: 8 x 3.2 cm rounded-rectangle body,
                          11.5 cm tall, its shoulder narrowing to the neck
  atomiser_body.obj       the held-out perfume_wrist atomiser: a squat round bottle, 6.8 cm across
                          at its widest and 7 cm tall, with a narrow neck
"""
import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent


def loft(outline, profile):
    """outline: the points (x, y) of a closed convex curve about the z axis, counter-clockwise;
    profile: (scale, z) from the axis at the bottom (scale 0) round to the axis at the top."""
    segments = len(outline)
    vertices, first = [], []
    for r, z in profile:
        first.append(len(vertices))
        if r == 0:
            vertices.append((0.0, 0.0, z))
        else:
            for x, y in outline:
                vertices.append((r * x, r * y, z))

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


def lathe(profile, segments):
    """profile: (radius, z) from the axis at the bottom round to the axis at the top."""
    circle = [(math.cos(2 * math.pi * j / segments), math.sin(2 * math.pi * j / segments))
              for j in range(segments)]
    return loft(circle, profile)


def rounded_rectangle(half_x, half_y, corner, per_corner):
    """A rectangle of half extents half_x, half_y with corners rounded to radius corner."""
    points = []
    for cx, cy, start in ((half_x - corner, half_y - corner, 0.0),
                          (-half_x + corner, half_y - corner, 0.5 * math.pi),
                          (-half_x + corner, -half_y + corner, math.pi),
                          (half_x - corner, -half_y + corner, 1.5 * math.pi)):
        for k in range(per_corner + 1):
            a = start + 0.5 * math.pi * k / per_corner
            points.append((cx + corner * math.cos(a), cy + corner * math.sin(a)))
    return points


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

    # Held-out tools (examples/mujoco/tasks/held_out/).
    outline = rounded_rectangle(0.040, 0.016, 0.010, 6)
    foot = [(0.94 + 0.06 * math.sin(math.pi / 2 * k / 3), 0.003 * (1 - math.cos(math.pi / 2 * k / 3)))
            for k in range(4)]
    shoulder = [(1.0 - 0.55 * (1 - math.cos(math.pi / 2 * k / 5)), 0.095 + 0.02 * math.sin(math.pi / 2 * k / 5))
                for k in range(6)]
    profile = [(0.0, 0.0)] + foot + [(1.0, 0.05)] + shoulder + [(0.0, 0.115)]
    vertices, faces = loft(outline, profile)
    write_obj(HERE / "flat_pump_bottle.obj", vertices, faces,
              "flat pump bottle: 8 x 3.2 cm rounded rectangle, 11.5 cm tall, shoulder to the neck")
    print(f"flat_pump_bottle.obj: {len(vertices)} vertices, {len(faces)} triangles")

    body = [(0.022 + 0.012 * math.sin(math.pi * k / 10), 0.062 * k / 10) for k in range(11)]
    body[-1] = (0.010, 0.062)
    profile = [(0.0, 0.0)] + body[:-1] + [(0.010, 0.062), (0.008, 0.064), (0.008, 0.070), (0.0, 0.070)]
    vertices, faces = lathe(profile, 72)
    write_obj(HERE / "atomiser_body.obj", vertices, faces,
              "perfume atomiser body: squat round bottle, 6.8 cm across, 7 cm tall, narrow neck")
    print(f"atomiser_body.obj: {len(vertices)} vertices, {len(faces)} triangles")


if __name__ == "__main__":
    main()
