"""What the pvpython tests here share: their command line, checks that collect failures (a test
goes on after one, to report every failure at once), the VTK errors caught from the output
window, and the comparison of a screenshot with its baseline by vtkTesting.

VTK is imported inside the functions, so that a test may import this before paraview.simple.
"""
import argparse
import os
import sys

failures = []
_collected_errors = []


def parse_arguments(plugin_xml=False):
    """The options CMakeLists.txt passes; the temp dir is made."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--plugin", required=True, help="the built plugin library (OBuffer.so)")
    if plugin_xml:
        parser.add_argument("--plugin-xml", required=True,
                            help="the plugin's server-manager XML")
    parser.add_argument("--data", required=True, help="Testing/Data")
    parser.add_argument("--baseline-dir", required=True, help="Testing/Data/Baseline")
    parser.add_argument("--temp-dir", required=True, help="where test images and files go")
    parser.add_argument("--threshold", type=float, default=10.0,
                        help="vtkTesting image threshold (vtkImageDifference's thresholded error)")
    args = parser.parse_args()
    os.makedirs(args.temp_dir, exist_ok=True)
    return args


def check(condition, message):
    """Record a failed check."""
    if not condition:
        failures.append(message)
        print("FAILED: " + message, flush=True)
    return condition


def collect_errors():
    """From now on, keep every VTK / server-manager error (e.g. a property whose command the VTK
    class lacks) of the output window's ErrorEvent. The window itself stays: pvpython prints
    through it."""
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand, vtkOutputWindow

    @calldata_type(VTK_STRING)
    def on_error(caller, event, text):
        _collected_errors.append(str(text))

    vtkOutputWindow.GetInstance().AddObserver(vtkCommand.ErrorEvent, on_error)


def take_errors():
    """The errors collected since the last call."""
    taken = list(_collected_errors)
    del _collected_errors[:]
    return taken


def read_png(path):
    from vtkmodules.vtkIOImage import vtkPNGReader
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    return reader


def thresholded_error(file_a, file_b):
    """vtkImageDifference's thresholded error between two PNG files: vtkTesting's measure."""
    from vtkmodules.vtkImagingCore import vtkImageDifference
    a, b = read_png(file_a), read_png(file_b)
    difference = vtkImageDifference()
    difference.SetInputConnection(a.GetOutputPort())
    difference.SetImageConnection(b.GetOutputPort())
    difference.Update()
    return difference.GetThresholdedError()


def compare_with_baseline(path, name, args):
    """Check the PNG at `path` against baseline-dir/name with vtkTesting at --threshold (which
    writes the difference images to temp-dir when it fails); returns (passed, error)."""
    from vtkmodules.vtkTestingRendering import vtkTesting
    testing = vtkTesting()
    testing.AddArgument("-V")
    testing.AddArgument(os.path.join(args.baseline_dir, name))
    testing.AddArgument("-T")
    testing.AddArgument(args.temp_dir)
    passed = testing.RegressionTest(read_png(path), args.threshold) == vtkTesting.PASSED
    baseline = os.path.join(args.baseline_dir, name)
    # The same measure, to report it when the test passes too.
    error = thresholded_error(path, baseline) if os.path.isfile(baseline) else float("nan")
    check(passed, "%s differs from the baseline by more than the threshold %g (see %s)"
          % (name, args.threshold, args.temp_dir))
    return passed, error


def finish():
    """Exit non-zero (ctest's failure) when a check failed or an unexpected error was seen."""
    for error in take_errors():
        check(False, "unexpected error: " + error)
    if failures:
        print("%d check(s) failed" % len(failures))
        sys.exit(1)
    print("all checks passed")
