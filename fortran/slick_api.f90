!> The only module f2py reads: flat arrays of C kinds, no optional arguments, no derived
!> types, every failure returned as a status and a message (see docs/model.md for what
!> each routine computes). The last run is kept here for the result getters.
module slick_api
  use, intrinsic :: iso_c_binding, only: c_double, c_int
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use slick_kinds, only: dp
  use slick_status, only: status_ok, status_bad_value
  use slick_case, only: case_config, read_case, write_case
  use slick_simulation, only: run_record, run_case
  use slick_kernels, only: kernel_value, kernel_derivative, kernel_support_factor
  use slick_neighbours, only: pair_list, find_pairs
  use slick_boundary, only: make_planes, plane_set, collide_with_planes
  use slick_particles, only: particle_set, allocate_particles
  use slick_scene, only: build_model
  use slick_equations, only: sph_model, rate_set, allocate_rates, evaluate_kernels, &
                             renormalise_density, equation_of_state, compute_rates
  use slick_oils, only: oil_count, oil_name, oil_density_of, oil_viscosity_of, oil_note
  !$ use omp_lib, only: omp_set_num_threads
  implicit none
  ! No `private` default here: with it, f2py 2.4 fails on every character argument
  ! (crackfortran's character_backward_compatibility_hook). Every procedure below is
  ! meant for Python; the kept state is private on its own.

  type(run_record), private, save :: last_run

contains

  !> Read and run a case file; `label` is how messages name it, `quiet` /= 0 silences
  !> the progress lines, `resume` /= 0 goes on from the run directory's checkpoint.
  subroutine run(path, label, quiet, resume, status, message)
    character(len=*), intent(in) :: path, label
    integer(c_int), intent(in) :: quiet, resume
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    type(case_config) :: case
    integer :: code
    call read_case(path, label, case, code, message)
    if (code == status_ok) then
      if (quiet /= 0) case%output%progress = .false.
      call run_case(case, resume /= 0, last_run, code, message)
    end if
    status = code
  end subroutine run

  !> Threads of the following runs (OpenMP); without OpenMP, nothing changes.
  subroutine set_threads(count)
    integer(c_int), intent(in) :: count
    !$ call omp_set_num_threads(max(1, int(count)))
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

  subroutine result_sizes(rows, particles, oil, steps)
    integer(c_int), intent(out) :: rows, particles, oil, steps
    rows = 0
    if (allocated(last_run%time)) rows = size(last_run%time)
    particles = last_run%particles%count
    oil = last_run%oil_particles
    steps = last_run%steps
  end subroutine result_sizes

  subroutine result_series(rows, time, diameter, left, right)
    integer(c_int), intent(in) :: rows
    real(c_double), intent(out) :: time(rows), diameter(rows), left(rows), right(rows)
    time = last_run%time(1:rows)
    diameter = last_run%diameter(1:rows)
    left = last_run%left_front(1:rows)
    right = last_run%right_front(1:rows)
  end subroutine result_series

  subroutine result_particles(n, x, y, vx, vy, density, pressure, smoothing_length, mass)
    integer(c_int), intent(in) :: n
    real(c_double), intent(out) :: x(n), y(n), vx(n), vy(n), density(n), pressure(n)
    real(c_double), intent(out) :: smoothing_length(n), mass(n)
    associate (p => last_run%particles)
      x = p%x(1:n); y = p%y(1:n); vx = p%vx(1:n); vy = p%vy(1:n)
      density = p%density(1:n); pressure = p%pressure(1:n)
      smoothing_length = p%smoothing_length(1:n); mass = p%mass(1:n)
    end associate
  end subroutine result_particles

  subroutine result_scalars(wall_time, max_courant, stable_time_step, fay_final, collisions)
    real(c_double), intent(out) :: wall_time, max_courant, stable_time_step, fay_final
    integer(c_int), intent(out) :: collisions
    wall_time = last_run%wall_time
    max_courant = last_run%health%max_courant
    stable_time_step = last_run%stable_time_step
    fay_final = last_run%fay_final
    collisions = last_run%collisions
  end subroutine result_scalars

  subroutine result_directory(directory, warning)
    character(len=1024), intent(out) :: directory
    character(len=512), intent(out) :: warning
    directory = last_run%directory
    warning = last_run%warning
  end subroutine result_directory

  !> W and dW/dr of kernel `kind` (1 cubic spline, 2 Wendland C2) in `dims` dimensions.
  subroutine kernel_values(kind, dims, n, r, h, w, dwdr)
    integer(c_int), intent(in) :: kind, dims, n
    real(c_double), intent(in) :: r(n), h
    real(c_double), intent(out) :: w(n), dwdr(n)
    w = kernel_value(int(kind), int(dims), real(r, dp), real(h, dp))
    dwdr = kernel_derivative(int(kind), int(dims), real(r, dp), real(h, dp))
  end subroutine kernel_values

  !> Pairs closer than the mean support of the two particles plus `skin`, from the cell
  !> list, moving pairs first; count
  !> may exceed capacity, in which case only the first capacity pairs are returned.
  !> Non-finite positions or supports <= 0 give count = -1.
  subroutine neighbour_pairs(n, x, y, support, skin, mobile, capacity, count, first, second)
    integer(c_int), intent(in) :: n, mobile, capacity
    real(c_double), intent(in) :: x(n), y(n), support(n), skin
    integer(c_int), intent(out) :: count, first(capacity), second(capacity)
    type(pair_list) :: pairs
    integer :: kept
    first = 0
    second = 0
    if (.not. all(ieee_is_finite(x) .and. ieee_is_finite(y)) .or. any(support <= 0.0_dp) &
        .or. .not. all(ieee_is_finite(support))) then
      count = -1
      return
    end if
    call find_pairs(x, y, support, skin, int(mobile), pairs)
    count = pairs%count
    kept = min(pairs%count, int(capacity))
    first(1:kept) = pairs%i(1:kept)
    second(1:kept) = pairs%j(1:kept)
  end subroutine neighbour_pairs

  !> Eqs. 7-8 for particles against planes through (px, py) with normals (nx, ny).
  subroutine collide(n, x, y, vx, vy, planes, px, py, nx, ny, restitution, radius, collisions)
    integer(c_int), intent(in) :: n, planes
    real(c_double), intent(inout) :: x(n), y(n), vx(n), vy(n)
    real(c_double), intent(in) :: px(planes), py(planes), nx(planes), ny(planes)
    real(c_double), intent(in) :: restitution, radius
    integer(c_int), intent(out) :: collisions
    type(plane_set) :: set
    integer :: impacts
    set = make_planes(px, py, nx, ny)
    call collide_with_planes(set, restitution, radius, x, y, vx, vy, impacts)
    collisions = impacts
  end subroutine collide

  !> Rates of Eqs. 1, 2, 5 and 6 for given particles under the model of a case file.
  !> With renormalise /= 0 the density is first replaced by Eq. 4 (and returned so).
  !> Particles after `mobile` are fixed.
  subroutine sph_rates(path, n, mobile, renormalise, x, y, vx, vy, mass, density, &
                       smoothing_length, pressure, drho, ax, ay, dh, status, message)
    character(len=*), intent(in) :: path
    integer(c_int), intent(in) :: n, mobile, renormalise
    real(c_double), intent(in) :: x(n), y(n), vx(n), vy(n), mass(n), smoothing_length(n)
    real(c_double), intent(inout) :: density(n)
    real(c_double), intent(out) :: pressure(n), drho(n), ax(n), ay(n), dh(n)
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    type(case_config) :: case
    type(sph_model) :: model
    type(particle_set) :: particles
    type(pair_list) :: pairs
    type(rate_set) :: rates
    integer :: code, m

    pressure = 0.0_dp; drho = 0.0_dp; ax = 0.0_dp; ay = 0.0_dp; dh = 0.0_dp
    call read_case(path, path, case, code, message)
    status = code
    if (code /= status_ok) return
    m = int(mobile)
    if (m < 1 .or. m > n) then
      status = status_bad_value
      message = 'sph_rates: mobile must lie in 1..n'
      return
    end if
    model = build_model(case)
    call allocate_particles(particles, int(n), m)
    particles%x = x; particles%y = y; particles%vx = vx; particles%vy = vy
    particles%mass = mass; particles%density = density
    particles%smoothing_length = smoothing_length
    ! Fixed particles keep the sound speed of the oil at rest; their pressure is unused.
    particles%sound_speed = sqrt(model%eos_gamma * model%eos_b / model%rest_density)
    call find_pairs(particles%x, particles%y, kernel_support_factor * smoothing_length, 0.0_dp, &
                    m, pairs)
    call evaluate_kernels(model, particles%x, particles%y, particles%smoothing_length, pairs)
    call allocate_rates(rates, m)
    if (renormalise /= 0) call renormalise_density(model, particles, pairs, rates)
    call equation_of_state(model, particles)
    call compute_rates(model, particles, pairs, rates)
    density = particles%density
    pressure = particles%pressure
    drho(1:m) = rates%density; ax(1:m) = rates%ax; ay(1:m) = rates%ay
    dh(1:m) = rates%smoothing_length
  end subroutine sph_rates

end module slick_api
