!> The only module f2py reads for pyslick._slick: flat arrays of C kinds, no optional
!> arguments, no derived types, every failure returned as a status and a message.
!>
!> A run's results reach Python one way: through the files of its run directory, which
!> `run` names and pyslick.load_result reads. The tables Python needs (statuses, case
!> variables, oil presets, Fay's laws, the build) come from the modules that own them.
!> Test probes of the solver's parts are in slick_probes (pyslick._probes).
module slick_api
  use, intrinsic :: iso_c_binding, only: c_double, c_int
  use slick_kinds, only: dp, dims, precision_name
  use slick_status, only: status_ok, status_count, status_codes, status_names, status_meanings
  use slick_case, only: case_config, read_case, write_case, variable_count, variable_group, &
                        variable_name, variable_kind, variable_is_free
  use slick_simulation, only: run_record, run_case
  use slick_oils, only: oil_count, oil_name, oil_density_of, oil_viscosity_of, oil_note
  use slick_fay, only: fay_radius, fay_coefficient, inertial_viscous_transition, &
                       viscous_tension_transition
  use slick_threads, only: request_threads
  use slick_progress, only: read_progress
  use slick_build, only: solver_digest
  implicit none
  ! No `private` default here: with it, f2py 2.4 fails on every character argument
  ! (crackfortran's character_backward_compatibility_hook). Every procedure below is
  ! meant for Python.

contains

  !> Read and run a case file; `label` is how messages name it. `quiet` 0 writes the
  !> lines the executable writes, 1 none, 2 the header and warnings as pyslick's and no
  !> progress lines (Python draws them from `progress`). `resume` /= 0 goes on from the
  !> run directory's checkpoint.
  !> `directory` is the run directory written. Python's other threads run meanwhile.
  subroutine run(path, label, quiet, resume, overwrite, status, message, directory)
    !f2py threadsafe
    character(len=*), intent(in) :: path, label
    integer(c_int), intent(in) :: quiet, resume, overwrite
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    character(len=1024), intent(out) :: directory
    type(case_config) :: case
    type(run_record) :: record
    integer :: code
    directory = ''
    call read_case(path, label, case, code, message)
    if (code == status_ok) then
      if (quiet == 1) case%output%progress = .false.
      call run_case(case, resume /= 0, overwrite /= 0, record, code, message, 'pyslick', &
                    caller_draws_progress=quiet == 2)
      directory = record%directory
    end if
    status = code
  end subroutine run

  !> The step the run in progress in this process has reached and its steps in all (0
  !> and 0 when none runs): read by another Python thread while `run` runs.
  subroutine progress(step, total)
    !f2py threadsafe
    integer(c_int), intent(out) :: step, total
    integer :: reached, steps
    call read_progress(reached, steps)
    step = reached
    total = steps
  end subroutine progress

  !> Threads of the following runs (OpenMP); 0 lets each run choose (slick_threads).
  subroutine set_threads(count)
    integer(c_int), intent(in) :: count
    call request_threads(int(count))
  end subroutine set_threads

  !> Read and check a case file without running it.
  subroutine check(path, label, status, message)
    character(len=*), intent(in) :: path, label
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    type(case_config) :: case
    integer :: code
    call read_case(path, label, case, code, message)
    status = code
  end subroutine check

  !> Read and check a case file and write it back with every default filled in.
  subroutine write_effective(path, label, destination, status, message)
    character(len=*), intent(in) :: path, label, destination
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    type(case_config) :: case
    integer :: code
    call read_case(path, label, case, code, message)
    if (code == status_ok) call write_case(case, destination, code, message)
    status = code
  end subroutine write_effective

  !> The build: its precision ('double', 'single' or 'mixed'), space dimensions and
  !> identity (slick_build: the digest of its sources and options).
  subroutine build_info(precision, dimensions, digest)
    character(len=16), intent(out) :: precision, digest
    integer(c_int), intent(out) :: dimensions
    precision = precision_name
    dimensions = dims
    digest = solver_digest
  end subroutine build_info

  !> How many exit statuses there are.
  subroutine status_table_size(count)
    integer(c_int), intent(out) :: count
    count = status_count
  end subroutine status_table_size

  !> Exit status k (1-based) of slick_status: its code, name and meaning.
  subroutine status_entry(k, code, name, meaning)
    integer(c_int), intent(in) :: k
    integer(c_int), intent(out) :: code
    character(len=16), intent(out) :: name
    character(len=96), intent(out) :: meaning
    code = -1
    name = ''
    meaning = ''
    if (k < 1 .or. k > status_count) return
    code = status_codes(k)
    name = status_names(k)
    meaning = status_meanings(k)
  end subroutine status_entry

  !> How many case variables there are.
  subroutine variable_table_size(count)
    integer(c_int), intent(out) :: count
    count = variable_count
  end subroutine variable_table_size

  !> Case variable k (1-based): its group, name, kind (real, integer, logical, name,
  !> path, planes) and whether it changes no result (result_free /= 0).
  subroutine variable_entry(k, group, name, kind, result_free)
    integer(c_int), intent(in) :: k
    character(len=16), intent(out) :: group, kind
    character(len=32), intent(out) :: name
    integer(c_int), intent(out) :: result_free
    group = ''
    name = ''
    kind = ''
    result_free = 0
    if (k < 1 .or. k > variable_count) return
    group = variable_group(k)
    name = variable_name(k)
    kind = variable_kind(k)
    result_free = merge(1, 0, variable_is_free(k))
  end subroutine variable_entry

  !> How many oil presets there are.
  subroutine oil_preset_count(count)
    integer(c_int), intent(out) :: count
    count = oil_count
  end subroutine oil_preset_count

  !> Oil preset k (1-based): name, density (kg/m3), dynamic viscosity (Pa s), note.
  subroutine oil_preset(k, name, density, viscosity, note)
    integer(c_int), intent(in) :: k
    character(len=64), intent(out) :: name, note
    real(c_double), intent(out) :: density, viscosity
    name = ''
    note = ''
    density = 0.0_dp
    viscosity = 0.0_dp
    if (k < 1 .or. k > oil_count) return
    name = oil_name(k)
    note = oil_note(k)
    density = oil_density_of(int(k))
    viscosity = oil_viscosity_of(int(k))
  end subroutine oil_preset

  !> Fay's law `law` (1 gravity-inertial, 2 gravity-viscous, 3 surface tension-viscous),
  !> axisymmetric when axisymmetric /= 0, at the n times t (slick_fay): the radius or
  !> half-length r in m, and the law's coefficient.
  subroutine fay_radii(law, axisymmetric, n, t, amount, delta, g, nu, sigma, water_density, &
                       r, coefficient)
    integer(c_int), intent(in) :: law, axisymmetric, n
    real(c_double), intent(in) :: t(n), amount, delta, g, nu, sigma, water_density
    real(c_double), intent(out) :: r(n), coefficient
    r = fay_radius(int(law), axisymmetric /= 0, t, amount, delta, g, nu, sigma, water_density)
    coefficient = fay_coefficient(int(law), axisymmetric /= 0)
  end subroutine fay_radii

  !> Fay's transition times (axisymmetric), in s: gravity-inertial to gravity-viscous,
  !> and gravity-viscous to surface tension-viscous.
  subroutine fay_transitions(volume, delta, g, nu, sigma, water_density, inertial_viscous, &
                             viscous_tension)
    real(c_double), intent(in) :: volume, delta, g, nu, sigma, water_density
    real(c_double), intent(out) :: inertial_viscous, viscous_tension
    inertial_viscous = inertial_viscous_transition(volume, delta, g, nu)
    viscous_tension = viscous_tension_transition(volume, delta, g, nu, sigma, water_density)
  end subroutine fay_transitions

end module slick_api
