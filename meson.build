project('pyslick', 'fortran', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>= 1.1',
  default_options: ['buildtype=release', 'warning_level=1', 'fortran_std=f2018'])

fortran_flags = ['-fimplicit-none']
add_project_arguments(fortran_flags, language: 'fortran')
# -Dnative=true: AVX2 and FMA where the processor has them. Off by default, so that a
# build can be copied to any x86-64 machine and gives the numbers of the docs.
if get_option('native')
  foreach language : ['fortran', 'c']
    if not meson.get_compiler(language).has_argument('-march=native')
      error('-Dnative=true: the ' + language + ' compiler does not take -march=native')
    endif
    add_project_arguments('-march=native', language: language)
  endforeach
endif

# The solver: one static library, linked into the executable and the Python extension.
solver_sources = files(
  'fortran/slick_kinds.f90',
  'fortran/slick_status.f90',
  'fortran/slick_kernels.f90',
  'fortran/slick_oils.f90',
  'fortran/slick_namelist.f90',
  'fortran/slick_case.f90',
  'fortran/slick_particles.f90',
  'fortran/slick_neighbours.f90',
  'fortran/slick_equations.f90',
  'fortran/slick_boundary.f90',
  'fortran/slick_health.f90',
  'fortran/slick_scene.f90',
  'fortran/slick_files.f90',
  'fortran/slick_signals.f90',
  'fortran/slick_signals.c',
  'fortran/slick_output.f90',
  'fortran/slick_checkpoint.f90',
  'fortran/slick_integrator.f90',
  'fortran/slick_simulation.f90',
  'fortran/slick_api.f90',
)
# OpenMP threads the loops over pairs (OMP_NUM_THREADS); without it the code is serial.
openmp = dependency('openmp', language: 'fortran', required: false)
solver = static_library('slick', solver_sources, pic: true, dependencies: openmp)

executable('slick_sph', 'fortran/slick_sph.f90', link_with: solver, dependencies: openmp)

# f2py only generates the C wrapper of the thin API module; meson compiles it.
py = import('python').find_installation(pure: false)
numpy_dep = dependency('numpy')
incdir_f2py = run_command(py,
  ['-c', 'import numpy.f2py; print(numpy.f2py.get_include())'],
  check: true).stdout().strip()

api_wrappers = custom_target('slick_api_wrappers',
  input: 'fortran/slick_api.f90',
  output: ['_slickmodule.c', '_slick-f2pywrappers2.f90'],
  command: [py, '-m', 'numpy.f2py', '@INPUT@', '-m', '_slick', '--lower',
            '--build-dir', '@OUTDIR@'])

py.extension_module('_slick',
  api_wrappers, incdir_f2py / 'fortranobject.c',
  include_directories: include_directories(incdir_f2py),
  link_with: solver,
  dependencies: [numpy_dep, openmp],
  install: true,
  subdir: 'pyslick')

py.install_sources(
  'pyslick/__init__.py',
  'pyslick/__main__.py',
  'pyslick/case.py',
  'pyslick/errors.py',
  'pyslick/fay.py',
  'pyslick/paper.py',
  'pyslick/sweep.py',
  'pyslick/calibrate.py',
  'pyslick/handoff.py',
  'pyslick/oils.py',
  'pyslick/result.py',
  'pyslick/runner.py',
  'pyslick/plot.py',
  subdir: 'pyslick')
