"""The ParaView recipe as a pvpython script: a run's solution.xdmf, warped by its displacement,
the simulated body mirrored into the whole embryo and seen from its ventral side, and a
cross-section at the scene's output.cross_section_z; one screenshot per colouring of each.

    pvpython scripts/paraview_warp.py results/alpha4/solution.xdmf /tmp/alpha4
    xvfb-run -a pvpython scripts/paraview_warp.py ...    # without a display (Debian's ParaView renders through X)

writes /tmp/alpha4_region.png and /tmp/alpha4_von_mises.png (the whole warped embryo from
below, ventral side up to the viewer, the anterior-posterior axis across) and, in 3D,
/tmp/alpha4_region_section.png and /tmp/alpha4_von_mises_section.png (the Slice normal to z at
the reference's cross-section, seen from the posterior pole, ventral down) at the last written
tau (``--time`` for another, ``--colour`` for other arrays, ``--size W H``, ``--run-json`` if
run.json is not beside the XDMF). ``region`` is drawn as categories with their names
(mesoderm, ectoderm, anterior, posterior), every other array on a continuous map. How many
Reflect filters make the whole embryo (one for a half body, the plane x = 0; two for a
quarter, then the plane z = 0) comes from run.json's ``body.symmetry`` (the body
``geometry.symmetry: auto`` chose). The section's z is output.cross_section_z (um from the
posterior pole) minus geometry.length / 2: the body's frame has the posterior pole at
z = -length/2 and the mirror plane at z = 0 (233 um -> z = -17 um, on the mirrored half of a
quarter body). Prints one JSON line: the dataset the reader gives, the time, the arrays the
warped body carries, its bounds (before mirroring), the body's symmetry, the reflections, the
section's z and the files written.

It stops with exit status 2 and one line when the file is not one grid carrying the arrays
asked for, or when there is nothing to render on: with no X display (DISPLAY unset or not
reachable) and a ParaView that renders through X only (Debian's), it says to run it under
``xvfb-run -a`` (``apt-get install xvfb``) instead of dying of SIGSEGV in the first render.
Runs under pvpython (ParaView 5.11), not the project's Python.
"""

import argparse
import ctypes
import ctypes.util
import json
import os
import sys
from pathlib import Path

from paraview import servermanager
from paraview.simple import (
    AppendDatasets,
    Calculator,
    ColorBy,
    GetActiveCamera,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    Hide,
    Reflect,
    ResetCamera,
    SaveScreenshot,
    Show,
    Slice,
    WarpByVector,
    Xdmf3ReaderS,
)

#: the region tags of the XDMF's ``region`` field (vfurrow_fenicsx.model.geometry.CELL_REGIONS,
#: which pvpython cannot import: tests/runs/test_series.py checks that the two agree), each with
#: a colour of its own hue (a categorical table: the mesoderm stands out of the ectoderm)
REGIONS = {1: ("mesoderm", (0.84, 0.15, 0.16)), 2: ("ectoderm", (0.12, 0.47, 0.71)),
           3: ("anterior", (0.17, 0.63, 0.17)), 4: ("posterior", (0.58, 0.40, 0.74))}
ANTERIOR, POSTERIOR = 3, 4
#: how the simulated body becomes the whole embryo: the mirror planes it was cut at
REFLECTIONS = {"full": [], "half": ["X"], "quarter": ["X", "Z"]}


def fail(message):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def check_display():
    """Refuse (exit 2, saying what to install) to render where the first render would crash:
    a ParaView whose render window needs X (vtkXOpenGLRenderWindow; EGL and OSMesa builds render
    offscreen without one) and no X server to talk to."""
    from vtkmodules.vtkRenderingCore import vtkRenderWindow

    window = vtkRenderWindow().GetClassName()  # the factory's: the build's kind of window
    if window != "vtkXOpenGLRenderWindow":
        return window
    display = os.environ.get("DISPLAY")
    reachable = False
    if display:
        library = ctypes.util.find_library("X11")
        if library is None:
            reachable = True  # cannot ask: let ParaView try
        else:
            x11 = ctypes.CDLL(library)
            x11.XOpenDisplay.restype = ctypes.c_void_p
            x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
            x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
            handle = x11.XOpenDisplay(display.encode())
            if handle:
                x11.XCloseDisplay(handle)
                reachable = True
    if not reachable:
        where = f"the X display {display!r} cannot be opened" if display else "DISPLAY is not set"
        fail(f"no display to render on ({where}) and this ParaView renders through X only ({window}; "
             "--force-offscreen-rendering needs a ParaView built with EGL or OSMesa): run it under "
             "'xvfb-run -a pvpython ...' (apt-get install xvfb), or from a desktop session")
    return window


def read_run_json(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def body_symmetry(record, bounds):
    """'full', 'half' or 'quarter': run.json's body (the body the run simulated), else its scene's
    geometry.symmetry, else the body's own bounds (a side on a mirror plane x = 0 or z = 0)."""
    if record:
        chosen = (record.get("body") or {}).get("symmetry") or record.get("scene", {}).get("geometry", {}).get("symmetry")
        if chosen in REFLECTIONS:
            return chosen
    tol = 1e-6 * max(bounds[1] - bounds[0], bounds[5] - bounds[4], 1.0)
    on_x, on_z = abs(bounds[0]) < tol, abs(bounds[4]) < tol and bounds[5] - bounds[4] > tol
    return "quarter" if on_x and on_z else "half" if on_x else "full"


def colour(display, view, name, centre):
    ColorBy(display, (centre, name))
    lut = GetColorTransferFunction(name)
    if name == "region":
        lut.InterpretValuesAsCategories = 1
        lut.AnnotationsInitialized = 1
        lut.Annotations = [str(v) for tag, (label, _) in REGIONS.items() for v in (tag, label)]
        lut.IndexedColors = [c for _, rgb in REGIONS.values() for c in rgb]
        lut.IndexedOpacities = [1.0] * len(REGIONS)
    else:
        display.RescaleTransferFunctionToDataRange(False, True)
        lut.ApplyPreset("Viridis (matplotlib)", True)
    display.SetScalarBarVisibility(view, True)
    return lut


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("xdmf")
    parser.add_argument("prefix", help="screenshots go to PREFIX_<array>.png and PREFIX_<array>_section.png")
    parser.add_argument("--time", type=float, default=None, help="tau to show (default: the last written)")
    parser.add_argument("--colour", nargs="+", default=["region", "von_mises"])
    parser.add_argument("--size", nargs=2, type=int, default=[800, 600])
    parser.add_argument("--run-json", default=None, help="the run's record (default: run.json beside the XDMF)")
    args = parser.parse_args()

    # 1. File > Open solution.xdmf with the Xdmf3 Reader S
    reader = Xdmf3ReaderS(FileName=[args.xdmf])
    times = list(reader.TimestepValues or [])
    if not times:
        fail(f"{args.xdmf}: no written time")
    time = times[-1] if args.time is None else min(times, key=lambda t: abs(t - args.time))
    reader.UpdatePipeline(time)
    dataset = servermanager.Fetch(reader).GetClassName()
    if dataset != "vtkUnstructuredGrid":
        fail(f"{args.xdmf}: the reader gives a {dataset}, not one grid")
    # 2. Warp By Vector with displacement, scale 1
    warped = WarpByVector(Input=reader, Vectors=["POINTS", "displacement"], ScaleFactor=1.0)
    warped.UpdatePipeline(time)
    arrays = {"POINTS": sorted(warped.PointData.keys()), "CELLS": sorted(warped.CellData.keys())}
    centres = {name: next((c for c, names in arrays.items() if name in names), None) for name in args.colour}
    for name, centre in centres.items():
        if centre is None:
            fail(f"the warped body has no array {name} (it has {', '.join(arrays['POINTS'] + arrays['CELLS'])})")
    bounds = servermanager.Fetch(warped).GetBounds()
    flat = bounds[5] - bounds[4] < 1e-9 * (bounds[1] - bounds[0])  # 2D: the section itself
    record = read_run_json(args.run_json or Path(args.xdmf).with_name("run.json"))
    symmetry = body_symmetry(record, bounds)
    # 3. the whole embryo: Reflect at x = 0 (a half or quarter body), then at z = 0 (a quarter)
    whole, planes = warped, [p for p in REFLECTIONS[symmetry] if not (flat and p == "Z")]
    for plane in planes:
        if plane == "Z" and "region" in arrays["CELLS"]:
            # the image of a quarter body's anterior cap (z > 0) is the posterior cap (z < 0): named so
            image = Reflect(Input=whole, Plane=plane, Center=0.0, CopyInput=0)
            image = Calculator(Input=image, AttributeType="Cell Data", ResultArrayName="region",
                               Function=f"region + (region == {ANTERIOR}) * {POSTERIOR - ANTERIOR}")
            whole = AppendDatasets(Input=[whole, image])
        else:
            whole = Reflect(Input=whole, Plane=plane, Center=0.0, CopyInput=1)
    whole.UpdatePipeline(time)
    # 4. the cross-section at the reference's z, in the body's frame
    section_z = None
    if not flat:
        if record is None:
            fail(f"{args.run_json or Path(args.xdmf).with_name('run.json')}: no run.json to take "
                 "output.cross_section_z and geometry.length from (give --run-json)")
        scene = record.get("scene", {})
        section_z = float(scene["output"]["cross_section_z"]) - float(scene["geometry"]["length"]) / 2
    check_display()  # before the first render: nothing to render on is a message, not SIGSEGV

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = list(args.size)
    view.ViewTime = time
    view.OrientationAxesVisibility = 0
    display = Show(whole, view)
    extent = servermanager.Fetch(whole).GetBounds()

    def ventral_camera():
        if flat:  # 2D: the ring face on, ventral (-y) down
            view.CameraPosition = [0.0, 0.0, 1.0]
            view.CameraViewUp = [0.0, 1.0, 0.0]
        else:  # 3D: from below (ventral is -y), the anterior-posterior axis z across
            view.CameraPosition = [0.0, -1.0, 0.0]
            view.CameraViewUp = [1.0, 0.0, 0.0]
        view.CameraFocalPoint = [0.0, 0.0, 0.0]
        view.CameraParallelProjection = 0
        ResetCamera(view)
        long_body = extent[5] - extent[4] > 2 * (extent[1] - extent[0])
        GetActiveCamera().Zoom(1.35 if long_body else 1.0)  # a long body: fill the width

    written = []
    for name in args.colour:
        display.SetScalarBarVisibility(view, False)  # the previous array's
        colour(display, view, name, centres[name])
        ventral_camera()
        path = f"{args.prefix}_{name}.png"
        SaveScreenshot(path, view, ImageResolution=list(args.size))
        written.append(path)
    if section_z is not None:
        if not extent[4] < section_z < extent[5]:
            fail(f"output.cross_section_z gives z = {section_z:g} um, outside the whole body's z "
                 f"{extent[4]:g} to {extent[5]:g}")
        cut = Slice(Input=whole)
        cut.SliceType = "Plane"
        cut.SliceType.Origin = [0.0, 0.0, section_z]
        cut.SliceType.Normal = [0.0, 0.0, 1.0]
        cut.UpdatePipeline(time)
        display.SetScalarBarVisibility(view, False)
        Hide(whole, view)
        shown = Show(cut, view)
        for name in args.colour:
            shown.SetScalarBarVisibility(view, False)
            colour(shown, view, name, centres[name])
            view.CameraPosition = [0.0, 0.0, section_z - 1.0]  # from the posterior pole, ventral down
            view.CameraFocalPoint = [0.0, 0.0, section_z]
            view.CameraViewUp = [0.0, 1.0, 0.0]
            ResetCamera(view)
            path = f"{args.prefix}_{name}_section.png"
            SaveScreenshot(path, view, ImageResolution=list(args.size))
            written.append(path)
    print(json.dumps({"dataset": dataset, "time": time, "times": len(times), "arrays": arrays,
                      "bounds": list(bounds), "symmetry": symmetry, "reflections": planes,
                      "whole_bounds": list(extent), "section_z": section_z, "written": written}))


if __name__ == "__main__":
    main()
