project('pyslick', 'fortran', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>= 1.1',
  default_options: ['buildtype=release', 'warning_level=1', 'fortran_std=f2018'])

# Generated modules (fypp) keep their table rows on one line each. The pair loops call
# one small routine per term (slick_pair_loops); at gfortran's default inlining limit
# they stay calls, and the pair loops run much slower (docs/performance.md measures it).
fortran_flags = ['-fimplicit-none', '-ffree-line-length-none',
                 '--param', 'max-inline-insns-auto=150']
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

# Modules written as fypp templates (fortran/*/*.fypp): the case table, the precision, the
# particle fields, the pair loops of each interaction. fypp writes the Fortran into the
# build directory.
fypp = find_program('fypp')
precision = get_option('precision')
generated = []
foreach template : ['base/slick_kinds', 'scene/slick_case', 'core/slick_particles',
                     'core/slick_pair_loops']
  name = template.split('/')[-1]
  generated += custom_target(name,
    input: 'fortran' / template + '.fypp',
    output: name + '.f90',
    command: [fypp, '-F', '-n', '--line-marker-format=gfortran5',
              '-DPRECISION="' + precision + '"', '@INPUT@', '@OUTPUT@'])
endforeach

# The solver: one static library, linked into the executable and the Python extension,
# by part (docs/architecture.md, "The modules and who uses whom").
solver_files = files(
  # base/: what every part uses: kinds, statuses, files
  'fortran/base/slick_files.c',
  'fortran/base/slick_files.f90',
  'fortran/base/slick_status.f90',
  # core/: the SPH method on a particle set
  'fortran/core/slick_axis.f90',
  'fortran/core/slick_boundary.f90',
  'fortran/core/slick_equations.f90',
  'fortran/core/slick_geometry.f90',
  'fortran/core/slick_hydrostatic_split.f90',
  'fortran/core/slick_integrator.f90',
  'fortran/core/slick_kernels.f90',
  'fortran/core/slick_level_coupling.f90',
  'fortran/core/slick_model.f90',
  'fortran/core/slick_neighbours.f90',
  'fortran/core/slick_phases.f90',
  'fortran/core/slick_refinement.f90',
  'fortran/core/slick_tait.f90',
  'fortran/core/slick_threads.f90',
  # scene/: a case and the scene it describes
  'fortran/scene/slick_fay.f90',
  'fortran/scene/slick_lattice.f90',
  'fortran/scene/slick_namelist.f90',
  'fortran/scene/slick_oils.f90',
  'fortran/scene/slick_scene.f90',
  # run/: a run: the time loop, its observers and files
  'fortran/run/slick_checkpoint.f90',
  'fortran/run/slick_health.f90',
  'fortran/run/slick_observers.f90',
  'fortran/run/slick_output.f90',
  'fortran/run/slick_profile.f90',
  'fortran/run/slick_progress.f90',
  'fortran/run/slick_signals.c',
  'fortran/run/slick_signals.f90',
  'fortran/run/slick_simulation.f90',
  # api/: what Python calls
  'fortran/api/slick_api.f90',
  'fortran/api/slick_probes.f90'
)
# The build's identity (slick_build): a digest of every source above, the templates and
# the options that change the numbers; it is rewritten whenever one of them changes.
py = import('python').find_installation(pure: false)
identity = custom_target('slick_build',
  input: files('scripts/solver_digest.py', 'fortran/base/slick_kinds.fypp',
               'fortran/scene/slick_case.fypp', 'fortran/core/slick_particles.fypp',
               'fortran/core/slick_pair_loops.fypp') + solver_files,
  output: 'slick_build.f90',
  command: [py, '@INPUT0@', '@OUTPUT@', precision, get_option('native').to_string(),
            '@INPUT@'])
solver_sources = generated + identity + solver_files
# OpenMP threads the loops over pairs (OMP_NUM_THREADS); without it the code is serial.
openmp = dependency('openmp', language: 'fortran', required: false)
solver = static_library('slick', solver_sources, pic: true, dependencies: openmp)

executable('slick_sph', 'fortran/api/slick_sph.f90',
           link_with: solver, dependencies: openmp)

# f2py only generates the C wrapper of the thin API module; meson compiles it.
numpy_dep = dependency('numpy')
incdir_f2py = run_command(py,
  ['-c', 'import numpy.f2py; print(numpy.f2py.get_include())'],
  check: true).stdout().strip()

# Two extensions, each from one thin module: _slick (the package's API) and _probes (the
# solver's parts, for the tests and the validation's measures).
foreach extension : [['_slick', 'fortran/api/slick_api.f90'],
                     ['_probes', 'fortran/api/slick_probes.f90']]
  wrappers = custom_target(extension[0] + '_wrappers',
    input: extension[1],
    output: [extension[0] + 'module.c', extension[0] + '-f2pywrappers2.f90'],
    command: [py, '-m', 'numpy.f2py', '@INPUT@', '-m', extension[0], '--lower',
              '--build-dir', '@OUTDIR@'])
  py.extension_module(extension[0],
    wrappers, incdir_f2py / 'fortranobject.c',
    # As a flag, not include_directories(): a venv inside the source tree (/.venv/) puts
    # numpy's headers there, and meson refuses absolute paths into the source tree.
    c_args: ['-I' + incdir_f2py],
    link_with: solver,
    dependencies: [numpy_dep, openmp],
    install: true,
    subdir: 'pyslick')
endforeach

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
  'pyslick/shallow_water.py',
  'pyslick/runner.py',
  'pyslick/analysis.py',
  'pyslick/convergence.py',
  'pyslick/ladder.py',
  'pyslick/batch.py',
  'pyslick/ticker.py',
  'pyslick/plot.py',
  subdir: 'pyslick')
# The studies of docs/validation.md (python -m pyslick validate).
py.install_sources(
  'pyslick/studies/__init__.py',
  'pyslick/studies/study.py',
  'pyslick/studies/floating.py',
  'pyslick/studies/circular.py',
  'pyslick/studies/spills.py',
  subdir: 'pyslick/studies')
