"""The user guide's ParaView recipe (docs/guide/outputs.md) as a pvpython script: a run's solution.xdmf, warped by its
displacement and coloured on the warped body, saved as one screenshot per colouring.

    pvpython scripts/paraview_warp.py results/alpha4/solution.xdmf /tmp/alpha4
    xvfb-run -a pvpython scripts/paraview_warp.py ...    # without a display (Debian's ParaView renders through X)

writes /tmp/alpha4_region.png and /tmp/alpha4_von_mises.png at the last written tau
(``--time`` for another, ``--colour`` for other arrays, ``--size W H``) and prints one JSON
line: the dataset the reader gives, the time, the arrays the warped body carries, its
bounds and the files written. It stops with exit status 2 and one line when the file is not
one grid carrying the arrays asked for. Runs under pvpython (ParaView 5.11), not the
project's Python.
"""

import argparse
import json
import sys

from paraview import servermanager
from paraview.simple import (
    ColorBy,
    GetActiveCamera,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    ResetCamera,
    SaveScreenshot,
    Show,
    WarpByVector,
    Xdmf3ReaderS,
)


def fail(message):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("xdmf")
    parser.add_argument("prefix", help="screenshots go to PREFIX_<array>.png")
    parser.add_argument("--time", type=float, default=None, help="tau to show (default: the last written)")
    parser.add_argument("--colour", nargs="+", default=["region", "von_mises"])
    parser.add_argument("--size", nargs=2, type=int, default=[800, 600])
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
    # 3. colour the warped body by each array
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = list(args.size)
    view.ViewTime = time
    view.OrientationAxesVisibility = 0
    display = Show(warped, view)
    bounds = servermanager.Fetch(warped).GetBounds()
    if bounds[5] - bounds[4] < 1e-9 * (bounds[1] - bounds[0]):  # 2D: the section, face on
        view.ResetActiveCameraToNegativeZ()
    else:  # 3D: from below the flank (ventral is -y), the anterior-posterior axis z across
        view.ResetActiveCameraToNegativeX()
        view.CameraPosition = [0.5, -1.0, 0.0]
        view.CameraFocalPoint = [0.0, 0.0, 0.0]
        view.CameraViewUp = [1.0, 0.5, 0.0]
    ResetCamera(view)
    GetActiveCamera().Zoom(1.5 if bounds[5] - bounds[4] > 2 * (bounds[1] - bounds[0]) else 1.0)  # a long body: fill the width
    written = []
    for name in args.colour:
        display.SetScalarBarVisibility(view, False)  # the previous array's
        ColorBy(display, (centres[name], name))
        display.RescaleTransferFunctionToDataRange(False, True)
        display.SetScalarBarVisibility(view, True)
        GetColorTransferFunction(name).ApplyPreset("Viridis (matplotlib)" if name != "region" else "Jet", True)
        path = f"{args.prefix}_{name}.png"
        SaveScreenshot(path, view, ImageResolution=list(args.size))
        written.append(path)
    print(json.dumps({"dataset": dataset, "time": time, "times": len(times), "arrays": arrays,
                      "bounds": list(bounds), "written": written}))


if __name__ == "__main__":
    main()
