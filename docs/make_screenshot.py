"""A ParaView-style picture of one real ringshear run, rendered headless with VTK.

Makes ``docs/paraview_snapshot.png`` (docs/engine.md):

1. writes ``SCENE`` (below) to ``WORKDIR/scene.yaml`` and runs it with the
   installed command, ``ringshear run scene.yaml -o run.nc`` (about 2-3 min on
   one core: ~9000 particles, settled, then sheared for 1 s), unless ``--run``
   names an existing shear file;
2. ``ringshear export-vtk run.nc vtk/`` (the files ParaView would open);
3. reads the last snapshot's .vtu back with VTK's XML reader and draws every
   particle as a sphere of its radius: mobile particles coloured by their
   displacement per second r dphi/dt (m s-1; ParaView's "Cool to Warm"
   map), glued wall particles grey, with a colour legend and axes, in an
   offscreen render window (EGL or OSMesa: no display needed), then writes
   the PNG.

The camera looks at the periodic cut face phi = 0 of the wedge from outside
and a little above: the face shows the shear band in (r, z) as the change from
blue (at rest with the inner cylinder) to red (turning with the outer bottom).

Usage: ``.venv/bin/python docs/make_screenshot.py [--workdir DIR] [--run RUN.nc] [-o PNG]``
(``vtk`` is in requirements.txt; the run needs ``NUMBA_CACHE_DIR`` only for speed).
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

DOCS = Path(__file__).resolve().parent
RINGSHEAR = Path(sys.executable).with_name("ringshear")

# the default profile's cell (config/config.yaml) at H = 0.02 m, mu = 0.4, sheared for 1 s
SCENE = {
    "name": "screenshot_H0.02_mu0.4",
    "geometry": {"R_i": 0.016, "R_s": 0.085, "R_o": 0.110, "wedge_angle_deg": 30.0},
    "material": {"mu": 0.4},
    "filling": {"fill_height": 0.02, "seed": 1},
    "preparation": {"max_time": 0.6, "dt_factor": 1.0},
    "shear": {"f_o": 0.1, "duration": 1.0, "snapshot_interval": 0.05, "energy_interval": 0.01,
              "checkpoint_interval": 0.5},
    "numerics": {"dt": 2.0e-5, "threads": 1},
}
SIZE = (1000, 510)                 # pixels
BACKGROUND = (0.32, 0.34, 0.43)    # ParaView's default background
GLUED_COLOUR = (0.75, 0.75, 0.75)


def ringshear(*args, cwd) -> None:
    cmd = [str(RINGSHEAR), *map(str, args)]
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=cwd, check=True)


def last_snapshot(pvd: Path) -> tuple[float, Path]:
    """(time, .vtu path) of the last data set of a ParaView collection."""
    sets = ET.parse(pvd).getroot().findall("./Collection/DataSet")
    if not sets:
        raise SystemExit(f"{pvd}: no data sets")
    return float(sets[-1].get("timestep")), pvd.parent / sets[-1].get("file")


def _offscreen_default() -> None:
    # without a display, go straight to EGL (the vtk wheel's fallback after a warning about X)
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def render(vtu: Path, t: float, scene: dict, png: Path) -> None:
    _offscreen_default()
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkDataSetAttributes
    from vtkmodules.vtkFiltersCore import vtkThreshold
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkIOImage import vtkPNGWriter
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.vtkRenderingAnnotation import vtkAxesActor, vtkScalarBarActor
    from vtkmodules.vtkRenderingCore import (vtkActor, vtkColorTransferFunction, vtkGlyph3DMapper, vtkRenderer,
                                             vtkRenderWindow, vtkTextActor, vtkWindowToImageFilter)
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401 - registers the OpenGL back end
    import vtkmodules.vtkRenderingFreeType  # noqa: F401 - text
    import vtkmodules.vtkRenderingContextOpenGL2  # noqa: F401

    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(vtu))
    reader.Update()
    grid = reader.GetOutput()
    n = grid.GetNumberOfPoints()
    if n == 0:
        raise SystemExit(f"{vtu}: VTK read no particles")
    glued = vtk_to_numpy(grid.GetPointData().GetArray("glued"))
    rate = vtk_to_numpy(grid.GetPointData().GetArray("displacement_rate"))
    g = scene["geometry"]
    omega = 2 * math.pi * scene["shear"]["f_o"]
    v_max = g["R_o"] * omega  # m s-1: the outer wall's speed

    def part(lo: float, hi: float):
        th = vtkThreshold()
        th.SetInputData(grid)
        th.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "glued")
        th.SetThresholdFunction(vtkThreshold.THRESHOLD_BETWEEN)
        th.SetLowerThreshold(lo)
        th.SetUpperThreshold(hi)
        th.Update()
        return th.GetOutput()

    sphere = vtkSphereSource()
    sphere.SetRadius(1.0)  # scaled by each particle's radius (m)
    sphere.SetThetaResolution(14)
    sphere.SetPhiResolution(10)

    def spheres(data, colour_by: str | None):
        mapper = vtkGlyph3DMapper()
        mapper.SetInputData(data)
        mapper.SetSourceConnection(sphere.GetOutputPort())
        mapper.SetScaleArray("radius")
        mapper.SetScaleModeToScaleByMagnitude()
        mapper.SetScaleFactor(1.0)
        if colour_by is None:
            mapper.ScalarVisibilityOff()
        else:
            mapper.SetInputArrayToProcess(vtkGlyph3DMapper.SCALE, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS,
                                          "radius")
            data.GetPointData().SetActiveAttribute(colour_by, vtkDataSetAttributes.SCALARS)
            mapper.SetScalarModeToUsePointData()
            mapper.ScalarVisibilityOn()
        actor = vtkActor()
        actor.SetMapper(mapper)
        return mapper, actor

    lut = vtkColorTransferFunction()  # ParaView's "Cool to Warm"
    lut.SetColorSpaceToDiverging()
    lut.AddRGBPoint(0.0, 0.231, 0.299, 0.754)
    lut.AddRGBPoint(v_max, 0.706, 0.016, 0.150)
    mobile = part(-0.5, 0.5)
    m_mapper, m_actor = spheres(mobile, "displacement_rate")
    m_mapper.SetLookupTable(lut)
    m_mapper.SetScalarRange(0.0, v_max)
    walls = part(0.5, 10.0)
    _, w_actor = spheres(walls, None)
    w_actor.GetProperty().SetColor(*GLUED_COLOUR)

    ren = vtkRenderer()
    ren.SetBackground(*BACKGROUND)
    ren.AddActor(m_actor)
    ren.AddActor(w_actor)
    bar = vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle("r dphi/dt (m s-1)")
    bar.SetNumberOfLabels(5)
    bar.SetLabelFormat("%.3f")
    bar.SetPosition(0.87, 0.12)
    bar.SetWidth(0.1)
    bar.SetHeight(0.72)
    bar.SetBarRatio(0.25)
    bar.UnconstrainedFontSizeOn()
    for prop, size in ((bar.GetTitleTextProperty(), 16), (bar.GetLabelTextProperty(), 14)):
        prop.SetFontSize(size)
        prop.ShadowOff()
        prop.ItalicOff()
    ren.AddViewProp(bar)
    n_mobile = int((glued == 0).sum())
    text = vtkTextActor()
    text.SetInput(f"{vtu.name}   t = {t:.2f} s   {n_mobile} mobile + {n - n_mobile} glued particles, coloured by "
                  f"displacement per second\nmu = {scene['material']['mu']}, H = {scene['filling']['fill_height']} m, "
                  f"f_o = {scene['shear']['f_o']} s-1, {g['wedge_angle_deg']:g} deg wedge, split at "
                  f"R_s = {g['R_s']} m; seen on the periodic face phi = 0")
    text.GetTextProperty().SetFontSize(16)
    text.SetDisplayPosition(12, SIZE[1] - 52)
    ren.AddViewProp(text)

    # camera: in front of the phi = 0 face (the x-z plane, particles at y >= 0), a little above
    x_mid, H = 0.5 * (g["R_i"] + g["R_o"]), scene["filling"]["fill_height"]
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(x_mid + 0.004, 0.01, 0.3 * H)
    cam.SetPosition(x_mid - 0.016, -0.16, 0.075)
    cam.SetViewUp(0, 0, 1)
    cam.SetViewAngle(30)
    cam.Zoom(1.2)
    ren.ResetCameraClippingRange()

    axes_ren = vtkRenderer()  # ParaView's orientation axes, bottom left
    axes_ren.SetViewport(0.0, 0.0, 0.14, 0.25)
    axes_ren.SetLayer(1)
    axes_ren.InteractiveOff()
    axes = vtkAxesActor()
    axes.SetShaftTypeToCylinder()
    axes.SetTotalLength(1, 1, 1)
    for cap in (axes.GetXAxisCaptionActor2D(), axes.GetYAxisCaptionActor2D(), axes.GetZAxisCaptionActor2D()):
        cap.GetTextActor().SetTextScaleModeToNone()
        cap.GetCaptionTextProperty().SetFontSize(14)
    axes_ren.AddActor(axes)
    acam = axes_ren.GetActiveCamera()
    direction = [p - f for p, f in zip(cam.GetPosition(), cam.GetFocalPoint(), strict=True)]
    norm = math.sqrt(sum(d * d for d in direction))
    acam.SetFocalPoint(0, 0, 0)
    acam.SetPosition(*(4.0 * d / norm for d in direction))
    acam.SetViewUp(0, 0, 1)
    axes_ren.ResetCameraClippingRange()

    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetNumberOfLayers(2)
    win.AddRenderer(ren)
    win.AddRenderer(axes_ren)
    win.SetSize(*SIZE)
    win.SetMultiSamples(8)
    win.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    writer = vtkPNGWriter()
    writer.SetCompressionLevel(9)
    writer.SetFileName(str(png))
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    print(f"{png} written ({png.stat().st_size / 1024:.0f} kB) with {type(win).__name__}: {n} particles of {vtu}, "
          f"colour range 0 .. {v_max:.4f} m s-1 (displacement_rate {rate[glued == 0].min():.3g} .. "
          f"{rate[glued == 0].max():.3g})")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--workdir", default="results/screenshot", help="folder of the run and its VTK files")
    p.add_argument("--run", help="an existing shear file to draw instead of running SCENE")
    p.add_argument("-o", "--output", default=str(DOCS / "paraview_snapshot.png"))
    args = p.parse_args(argv)
    work = Path(args.workdir).resolve()
    work.mkdir(parents=True, exist_ok=True)
    scene = SCENE
    if args.run:
        import netCDF4

        run = Path(args.run).resolve()
        with netCDF4.Dataset(run) as ds:
            import json

            scene = json.loads(ds.getncattr("scene"))
    else:
        (work / "scene.yaml").write_text(yaml.safe_dump(SCENE, sort_keys=False))
        run = work / "run.nc"
        if not run.exists():
            ringshear("run", "scene.yaml", "-o", run.name, "--progress-seconds", 20, cwd=work)
    vtk_dir = work / "vtk"
    ringshear("export-vtk", run, vtk_dir, cwd=work)
    stem = run.name[:-3] if run.name.endswith(".nc") else run.name
    t, vtu = last_snapshot(vtk_dir / f"{stem}.pvd")
    render(vtu, t, scene, Path(args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
