"""Run by tests/test_worked_example.py in a process of its own, against a tree the worked
example of docs/architecture.md has been applied to and built: the signal-velocity
viscosity conserves momentum in the planar and the ring geometry, acts, and a value it
does not know is refused. usage: worked_example_check.py BUILD_DIRECTORY WORK_DIRECTORY"""

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_axisymmetric import CIRCULAR, block  # noqa: E402
from test_equations import CONSERVATIVE, random_cloud  # noqa: E402


def probes_of(build: Path):
    found = sorted(build.glob("_probes*.so"))
    spec = importlib.util.spec_from_file_location("_probes", found[0])
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.slick_probes


def rates(probes, case: Path, phase, **fields):
    """The rates of the particles given by field, as tests/conftest.py's sph_rates, by the
    probes of the tree built here."""
    values = np.zeros((phase.size, int(probes.field_columns())), order="F")
    for name, column in fields.items():
        base, component = {"x": ("pos", 0), "y": ("pos", 1), "vx": ("vel", 0),
                           "vy": ("vel", 1)}.get(name, (name, 0))
        values[:, int(probes.field_column(base)) - 1 + component] = column
    got, status, message = probes.sph_rates(str(case), phase.astype(np.int32), 0, values)
    assert status == 0, message.decode().strip()
    return got


def main(build: Path, work: Path) -> None:
    probes = probes_of(build)
    # Planar: a random cloud of one fluid, the total rates (pressure and Eq. 6).
    x, y, vx, vy, mass, density, h = random_cloud()
    phase = np.ones(x.size, np.int32)
    accelerations = {}
    for form in ("monaghan1992", "signal_velocity"):
        case = work / f"planar-{form}.nml"
        case.write_text(CONSERVATIVE.format(gradient="symmetric", viscosity=".false.")
                        + f"&sph av_form = '{form}' /\n")
        got = rates(probes, case, phase, x=x, y=y, vx=vx, vy=vy, mass=mass,
                    density=density, smoothing_length=h)
        ax, ay = got[:, 1], got[:, 2]
        scale = np.sum(mass * np.hypot(ax, ay))
        print(f"planar {form}: |sum m a| / sum |m a| = "
              f"{abs(np.sum(mass * ax)) / scale:.1e}, {abs(np.sum(mass * ay)) / scale:.1e}")
        assert abs(np.sum(mass * ax)) < 1e-12 * scale and abs(np.sum(mass * ay)) < 1e-12 * scale
        accelerations[form] = ax
    assert np.max(np.abs(accelerations["signal_velocity"] - accelerations["monaghan1992"])) > 0
    # Rings: away from the axis, at rest density and without gravity the rates are Eq. 6's
    # alone; on rings of mass 2 pi r m a pair's forces are equal and opposite along z,
    # and their work is never positive.
    case = work / "ring-signal.nml"
    case.write_text(CIRCULAR.format(alpha=1.0) + "&sph av_form = 'signal_velocity' /\n")
    r, z, x, y, phase, density, mass, h = block(columns=15, rows=15, first_column=10)
    rng = np.random.default_rng(3)
    n = r.size
    vx = np.concatenate([rng.normal(0, 1, n), np.zeros(x.size - n)])
    vy = np.concatenate([rng.normal(0, 1, n), np.zeros(x.size - n)])
    got = rates(probes, case, phase, x=x, y=y, vx=vx, vy=vy, mass=mass, density=density,
                smoothing_length=h)
    ax, ay, ring = got[:n, 1], got[:n, 2], mass[:n]
    scale = np.sum(ring * np.hypot(ax, ay))
    work_done = np.sum(ring * (vx[:n] * ax + vy[:n] * ay))
    print(f"ring signal_velocity: |sum m a_z| / sum |m a| = {abs(np.sum(ring * ay)) / scale:.1e}, "
          f"work {work_done:.3e}")
    assert scale > 0 and abs(np.sum(ring * ay)) < 1e-12 * scale and work_done < 0
    # A form it does not know: the one line of a bad value, status 5.
    bad = work / "lax.nml"
    bad.write_text("&sph av_form = 'lax' /\n&time end_time = 0.01 /\n")
    completed = subprocess.run([str(build / "slick_sph"), str(bad)], capture_output=True,
                               text=True)
    print(completed.stderr.strip())
    assert completed.returncode == 5
    assert "&sph: av_form = 'lax' is not allowed; choose one of 'monaghan1992', " \
           "'signal_velocity'" in completed.stderr


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
