!> Test probes, the only module f2py reads for pyslick._probes: the solver's parts one at
!> a time (kernels, neighbour search, collisions, the SPH rates) on arrays given from
!> Python, so that tests can hold them against brute force and analytic values, and the
!> validation's measures can use the solver's own kernel. Arrays cross in double
!> precision and are converted to the build's kinds here.
module slick_probes
  use, intrinsic :: iso_c_binding, only: c_double, c_int
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use slick_kinds, only: dp, hp, wp, dims
  use slick_status, only: status_ok, status_bad_value
  use slick_case, only: case_config, read_case
  use slick_kernels, only: kernel_value, kernel_derivative, kernel_on_pairs, kernel_id
  use slick_phases, only: phase_table, add_phase, interaction_count, max_phases, &
                          moving_phase_count
  use slick_neighbours, only: pair_list, find_pairs
  use slick_boundary, only: make_planes, plane_set, collide_with_planes
  use slick_particles, only: particle_set, allocate_particles, allocate_half_steps, &
                             remap_particles, reorder_particles, real_field_columns, &
                             real_field_names, real_field_first, &
                             real_field_matrix, set_real_field_matrix
  use slick_model, only: sph_model
  use slick_scene, only: build_model, build_phases, split_water_of
  use slick_threads, only: automatic_thread_count, oversubscription
  use slick_axis, only: split_rings
  use slick_refinement, only: level_map, refine_particles, coarsen_particles, &
                               follow_layer, layer_floor
  use slick_hydrostatic_split, only: split_water, rest_state, exact_rest_state
  use slick_integrator, only: solver_state, start_solver, current_rates
  implicit none

contains

  !> W and dW/dr of kernel `kind` (1 cubic spline, 2 Wendland C2) in `dimensions`
  !> dimensions, by the reference formulas (slick_kernels' kernel_value and
  !> kernel_derivative).
  subroutine kernel_values(kind, dimensions, n, r, h, w, dwdr)
    integer(c_int), intent(in) :: kind, dimensions, n
    real(c_double), intent(in) :: r(n), h
    real(c_double), intent(out) :: w(n), dwdr(n)
    w = kernel_value(int(kind), int(dimensions), real(r, dp), real(h, dp))
    dwdr = kernel_derivative(int(kind), int(dimensions), real(r, dp), real(h, dp))
  end subroutine kernel_values

  !> The number kernel_values and kernel_pairs take for the kernel a case names
  !> (`&sph kernel`); 0 for a name the solver does not know.
  subroutine kernel_number(name, kind)
    character(len=*), intent(in) :: name
    integer(c_int), intent(out) :: kind
    kind = kernel_id(name)
  end subroutine kernel_number

  !> W and (dW/dr)/r by the solver's own branch-free loop (kernel_on_pairs), in the
  !> build's precision, for pairs at distance r with mean smoothing length h.
  subroutine kernel_pairs(kind, dimensions, n, r, h, w, gradient)
    integer(c_int), intent(in) :: kind, dimensions, n
    real(c_double), intent(in) :: r(n), h(n)
    real(c_double), intent(out) :: w(n), gradient(n)
    real(wp) :: w_solver(n), gradient_solver(n)
    call kernel_on_pairs(int(kind), int(dimensions), real(r, wp), real(h, wp), w_solver, &
                         gradient_solver)
    w = w_solver
    gradient = gradient_solver
  end subroutine kernel_pairs

  !> Pairs closer than the mean support of the two particles plus `skin`, from the cell
  !> list: particles 1..moving move (one phase), the rest are fixed (another). The pairs
  !> of two moving particles come first, then those with a fixed one. count may exceed
  !> capacity, in which case only the first capacity pairs are returned; non-finite
  !> positions or supports <= 0 give count = -1. `column` is each particle's cell column
  !> (band) at the build, `bands` their number.
  subroutine neighbour_pairs(n, x, y, support, skin, moving, capacity, count, first, second, &
                             column, bands)
    integer(c_int), intent(in) :: n, moving, capacity
    real(c_double), intent(in) :: x(n), y(n), support(n), skin
    integer(c_int), intent(out) :: count, first(capacity), second(capacity), column(n), bands
    type(pair_list) :: pairs
    type(phase_table) :: phases
    integer :: kind, kept, phase(n)
    real(hp) :: pos(n, dims)
    first = 0
    second = 0
    column = 0
    bands = 0
    count = -1
    if (.not. all(ieee_is_finite(x) .and. ieee_is_finite(y)) .or. any(support <= 0.0_dp) &
        .or. .not. all(ieee_is_finite(support)) .or. dims /= 2) return
    call add_phase(phases, 'moving', .true., 1.0_dp, 1.0_dp, 7.0_dp, 0.0_dp)
    call add_phase(phases, 'fixed', .false., 1.0_dp, 1.0_dp, 7.0_dp, 0.0_dp)
    phase = 1
    phase(moving + 1:) = 2
    pos(:, 1) = real(x, hp)
    pos(:, 2) = real(y, hp)
    call find_pairs(pos, real(support, wp), real(skin, wp), int(moving), phase, phases, pairs)
    count = 0
    do kind = 1, interaction_count
      associate (b => pairs%block(kind))
        kept = max(0, min(b%count, int(capacity) - count))
        first(count + 1:count + kept) = b%i(1:kept)
        second(count + 1:count + kept) = b%j(1:kept)
        count = count + b%count
      end associate
    end do
    bands = pairs%bands
    ! Cells are numbered with x slowest: a column's cells stand together.
    column = (pairs%cell_of - 1) / product(pairs%cells(2:)) + 1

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
    real(hp) :: pos(n, dims)
    real(wp) :: vel(n, dims)
    set = make_planes(reshape([px, py], [int(planes), dims]), &
                      reshape([nx, ny], [int(planes), dims]))
    pos(:, 1) = real(x, hp)
    pos(:, 2) = real(y, hp)
    vel(:, 1) = real(vx, wp)
    vel(:, 2) = real(vy, wp)
    call collide_with_planes(set, restitution, radius, pos, vel, impacts)
    x = pos(:, 1)
    y = pos(:, 2)
    vx = vel(:, 1)
    vy = vel(:, 2)
    collisions = impacts
  end subroutine collide

  !> Rates of Eqs. 1, 2, 5 and 6 for given particles under the model and phases of a case
  !> file, by the time step's own path (slick_integrator's current_rates: the pairs,
  !> kernels, Eq. 4, the equation of state, the axis's images and the sums, the particles
  !> in cell order, returned in the order given). phase(k) is each particle's row of the
  !> case's phase table (1 the oil; 2 its water, still or moving; 3 the tank's walls with
  !> moving water; 4 the axis's image slots), in blocks of increasing phase. With
  !> renormalise /= 0 the density is first replaced by Eq. 4 (and returned so).
  subroutine sph_rates(path, n, phase, renormalise, x, y, vx, vy, mass, density, &
                       smoothing_length, pressure, drho, ax, ay, dh, status, message)
    character(len=*), intent(in) :: path
    integer(c_int), intent(in) :: n, phase(n), renormalise
    real(c_double), intent(in) :: x(n), y(n), vx(n), vy(n), mass(n), smoothing_length(n)
    real(c_double), intent(inout) :: density(n)
    real(c_double), intent(out) :: pressure(n), drho(n), ax(n), ay(n), dh(n)
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    type(case_config) :: case
    type(solver_state) :: state
    integer :: code, p, counts(max_phases), m, given

    pressure = 0.0_dp; drho = 0.0_dp; ax = 0.0_dp; ay = 0.0_dp; dh = 0.0_dp
    call read_case(path, path, case, code, message)
    status = code
    if (code /= status_ok) return
    state%phases = build_phases(case)
    state%model = build_model(case, state%phases)
    if (any(phase < 1 .or. phase > state%phases%count) .or. any(phase(2:) < phase(:n - 1)) &
        .or. phase(1) /= 1) then
      status = status_bad_value
      message = 'sph_rates: phase must rise from 1 to the phases of the case'
      return
    end if
    do p = 1, max_phases
      counts(p) = count(phase == p)
    end do
    associate (particles => state%particles, phases => state%phases)
      call allocate_particles(particles, counts(1:phases%count), moving_phase_count(phases))
      particles%pos(:, 1) = real(x, hp); particles%pos(:, 2) = real(y, hp)
      particles%vel(:, 1) = real(vx, wp); particles%vel(:, 2) = real(vy, wp)
      particles%mass = real(mass, wp); particles%density = real(density, wp)
      particles%smoothing_length = real(smoothing_length, wp)
      do m = 1, n
        ! Fixed particles get the sound speed the scene gives them; their pressure is
        ! unused.
        p = phase(m)
        particles%sound_speed(m) = real(sqrt(phases%eos_gamma(p) * phases%eos_b(p) &
                                             / phases%rest_density(p)), wp)
      end do
    end associate
    state%skin = 0.0_wp
    call start_solver(state)
    call current_rates(state, renormalise /= 0)
    if (state%images_short) then
      status = status_bad_value
      message = 'sph_rates: too few axis image slots'
      return
    end if
    if (state%particles%count /= n) then
      status = status_bad_value
      message = 'sph_rates: the axis split rings larger than the case allows; give each '// &
                'particle at most 2 particle_spacing**2 in the meridian plane'
      return
    end if
    associate (particles => state%particles, rates => state%rates)
      ! Back to the order given: each particle's id is its place there.
      do m = 1, n
        given = particles%id(m)
        density(given) = particles%density(m)
        pressure(given) = particles%pressure(m)
        if (m > particles%moving) cycle
        drho(given) = rates%density(m)
        ax(given) = rates%acceleration(m, 1)
        ay(given) = rates%acceleration(m, 2)
        dh(given) = rates%smoothing_length(m)
      end do
    end associate
  end subroutine sph_rates

  !> The hydrostatic split of a case file at heights y (m): P_s (Pa) and the weight
  !> (N/m3) from the time loop's table, and the same in closed form.
  subroutine split_rest_state(path, n, y, pressure, weight, exact_pressure, exact_weight, &
                              status, message)
    character(len=*), intent(in) :: path
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: y(n)
    real(c_double), intent(out) :: pressure(n), weight(n), exact_pressure(n), exact_weight(n)
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    type(case_config) :: case
    type(sph_model) :: model
    type(phase_table) :: phases
    type(split_water) :: water
    real(wp) :: p, w
    integer :: code, k
    pressure = 0.0_dp; weight = 0.0_dp; exact_pressure = 0.0_dp; exact_weight = 0.0_dp
    call read_case(path, path, case, code, message)
    status = code
    if (code /= status_ok) return
    phases = build_phases(case)
    model = build_model(case, phases)
    if (model%split%depth <= 0.0_dp) then
      status = status_bad_value
      message = 'split_rest_state: the case has no hydrostatic split'
      return
    end if
    water = split_water_of(case, phases)
    do k = 1, n
      call rest_state(model%split, real(y(k), dp), p, w)
      pressure(k) = p
      weight(k) = w
      call exact_rest_state(water, model%split%level - real(y(k), dp), &
                            exact_pressure(k), exact_weight(k))
    end do
  end subroutine split_rest_state

  !> The threads a run takes when nobody chose (slick_threads).
  subroutine thread_count(processors, busy, particles, threads)
    integer(c_int), intent(in) :: processors, busy, particles
    integer(c_int), intent(out) :: threads
    threads = automatic_thread_count(int(processors), int(busy), int(particles))
  end subroutine thread_count

  !> slick_threads' warning for `threads` threads with `idle` processors idle ('' if none).
  subroutine thread_warning(threads, idle, warning)
    integer(c_int), intent(in) :: threads, idle
    character(len=512), intent(out) :: warning
    warning = oversubscription(int(threads), int(idle))
  end subroutine thread_warning

  !> The circular slick's splitting (slick_axis): oil particles (phase 1) at (x, y) with
  !> masses and densities, the axis at x = axis; those whose meridian area exceeds
  !> `largest` are split. Returns the grown set's positions, masses and ids (room for 2n).
  subroutine ring_split(n, x, y, vx, vy, mass, density, axis, largest, grown, gx, gy, gvx, &
                        gvy, gmass, gid)
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: x(n), y(n), vx(n), vy(n), mass(n), density(n), axis, largest
    integer(c_int), intent(out) :: grown, gid(2 * n)
    real(c_double), intent(out) :: gx(2 * n), gy(2 * n), gvx(2 * n), gvy(2 * n), gmass(2 * n)
    type(particle_set) :: particles
    integer :: splits, m
    call allocate_particles(particles, [int(n)], 1)
    particles%pos(:, 1) = real(x, hp); particles%pos(:, 2) = real(y, hp)
    particles%vel(:, 1) = real(vx, wp); particles%vel(:, 2) = real(vy, wp)
    particles%mass = real(mass, wp); particles%density = real(density, wp)
    particles%smoothing_length = 1.0_wp
    call split_rings(particles, 1, 1, real(axis, wp), real(largest, wp), splits)
    grown = particles%count
    gx = 0; gy = 0; gvx = 0; gvy = 0; gmass = 0; gid = 0
    m = particles%count
    gx(1:m) = particles%pos(:, 1); gy(1:m) = particles%pos(:, 2)
    gvx(1:m) = particles%vel(:, 1); gvy(1:m) = particles%vel(:, 2)
    gmass(1:m) = particles%mass; gid(1:m) = particles%id
  end subroutine ring_split

  !> The number of columns of field_remap's matrices: every real particle field, each
  !> vector component a column, the leapfrog's half-step fields last.
  subroutine field_columns(columns)
    integer(c_int), intent(out) :: columns
    columns = real_field_columns
  end subroutine field_columns

  !> The first column of the real particle field `name` in field_remap's matrices (0 for
  !> a name the table does not have).
  subroutine field_column(name, column)
    character(len=*), intent(in) :: name
    integer(c_int), intent(out) :: column
    integer :: k
    column = 0
    do k = 1, size(real_field_names)
      if (trim(real_field_names(k)) == trim(name)) column = real_field_first(k)
    end do
  end subroutine field_column

  !> The particle table's layouts (slick_particles): phases of `counts` particles, the
  !> first `moving_phases` moving, every real field from the columns of `values`
  !> (half-step fields with `halves` /= 0), laid out anew by `source` (remap_particles)
  !> or, with `permute` /= 0, reordered by the rank `source` (reorder_particles).
  !> Returns every field, the phases and the ids of the new layout.
  subroutine field_remap(phases, counts, moving_phases, halves, permute, n, columns, values, &
                         m, source, laid, phase, id)
    integer(c_int), intent(in) :: phases, counts(phases), moving_phases, halves, permute, n, &
                                  columns, m, source(m)
    real(c_double), intent(in) :: values(n, columns)
    real(c_double), intent(out) :: laid(m, columns)
    integer(c_int), intent(out) :: phase(m), id(m)
    type(particle_set) :: particles
    integer :: new_counts(phases), k
    call allocate_particles(particles, int(counts), int(moving_phases))
    if (halves /= 0) call allocate_half_steps(particles)
    call set_real_field_matrix(particles, real(values, dp))
    if (permute /= 0) then
      call reorder_particles(particles, int(source))
    else
      ! The new counts: as many per phase as `source` names particles of that phase.
      new_counts = [(count(source > sum(counts(1:k - 1)) .and. source <= sum(counts(1:k))), &
                     k = 1, phases)]
      call remap_particles(particles, new_counts, int(moving_phases), int(source))
    end if
    call real_field_matrix(particles, laid)
    phase = particles%phase
    id = particles%id
  end subroutine field_remap

  !> The levels' splitting or, with `coarsen`, merging (slick_refinement) of water
  !> particles (phase 1) at (x, y) with velocities, masses, densities, h and levels, the
  !> finest spacing `spacing`, and levels whose floors are `floor_height` (m, coarsest
  !> last, 0): those above their level's band are split, or those below it merged 4 at a
  !> time. Returns the particles after it (`count` of them, room for 4n: positions,
  !> velocities, masses, densities, h, levels and ids), the merges and the kinetic
  !> energy they took (J per m).
  subroutine level_change(n, x, y, vx, vy, mass, density, smoothing_length, level, spacing, &
                          levels, floor_height, coarsen, count, gx, gy, gvx, gvy, gmass, &
                          gdensity, gh, glevel, gid, merges, energy_lost)
    integer(c_int), intent(in) :: n, levels, level(n), coarsen
    real(c_double), intent(in) :: x(n), y(n), vx(n), vy(n), mass(n), density(n), &
                                  smoothing_length(n), spacing, floor_height(levels)
    integer(c_int), intent(out) :: count, glevel(4 * n), gid(4 * n), merges
    real(c_double), intent(out) :: gx(4 * n), gy(4 * n), gvx(4 * n), gvy(4 * n), &
                                   gmass(4 * n), gdensity(4 * n), gh(4 * n), energy_lost
    type(particle_set) :: particles
    type(level_map) :: map
    integer :: changes, m
    real(dp) :: lost
    call allocate_particles(particles, [int(n)], 1)
    particles%pos(:, 1) = real(x, hp); particles%pos(:, 2) = real(y, hp)
    particles%vel(:, 1) = real(vx, wp); particles%vel(:, 2) = real(vy, wp)
    particles%mass = real(mass, wp); particles%density = real(density, wp)
    particles%smoothing_length = real(smoothing_length, wp)
    particles%level = int(level)
    map%levels = int(levels)
    map%phase = 1
    map%spacing = real(spacing, dp)
    allocate (map%floor_height(0:levels - 1, 2))
    map%floor_height(:, 1) = real(floor_height, dp)
    map%floor_height(:, 2) = real(floor_height, dp)
    map%support_ratio = 2.0_dp * real(smoothing_length(1) / (spacing * 2.0_dp**level(1)), dp)
    merges = 0
    energy_lost = 0
    if (coarsen /= 0) then
      call coarsen_particles(particles, 1, 1, map, changes, lost)
      merges = changes
      energy_lost = lost
    else
      call refine_particles(particles, 1, 1, map, changes)
    end if
    count = particles%count
    gx = 0; gy = 0; gvx = 0; gvy = 0; gmass = 0; gdensity = 0; gh = 0; glevel = 0; gid = 0
    m = particles%count
    gx(1:m) = particles%pos(:, 1); gy(1:m) = particles%pos(:, 2)
    gvx(1:m) = particles%vel(:, 1); gvy(1:m) = particles%vel(:, 2)
    gmass(1:m) = particles%mass; gdensity(1:m) = particles%density
    gh(1:m) = particles%smoothing_length
    glevel(1:m) = particles%level; gid(1:m) = particles%id
  end subroutine level_change

  !> The layer criterion's map (slick_refinement::follow_layer) of oil particles at (x, y)
  !> of levels `level`: level 0's spacing `spacing`, particle_spacing's level `base`, N
  !> `layer_particles`, the water's surface at rest `surface` (m), the support's ratio to
  !> the spacing, the slick's centre, and `bins` bins from `low` of `width` (m). Returns
  !> each bin's level and the height above which its water takes that level (huge where
  !> the bin is not refined).
  subroutine layer_map(n, x, y, level, spacing, base, layer_particles, surface, &
                       support_ratio, centre, low, width, bins, bin_level, bin_floor)
    integer(c_int), intent(in) :: n, level(n), base, layer_particles, bins
    real(c_double), intent(in) :: x(n), y(n), spacing, surface, support_ratio, centre, low, &
                                  width
    integer(c_int), intent(out) :: bin_level(bins)
    real(c_double), intent(out) :: bin_floor(bins)
    type(particle_set) :: particles
    type(level_map) :: map
    integer :: k
    call allocate_particles(particles, [int(n)], 1)
    particles%pos(:, 1) = real(x, hp); particles%pos(:, 2) = real(y, hp)
    particles%level = int(level)
    map%levels = int(base) + 1
    map%base = int(base)
    map%spacing = real(spacing, dp)
    map%oil_phase = 1
    map%layer_particles = int(layer_particles)
    map%surface = real(surface, dp)
    map%support_ratio = real(support_ratio, dp)
    map%centre = real(centre, dp)
    map%layer_low = real(low, dp)
    map%layer_width = real(width, dp)
    allocate (map%layer_level(bins))
    call follow_layer(map, particles)
    bin_level = map%layer_level
    bin_floor = huge(1.0_c_double)
    where (bin_level < base) bin_floor = [(layer_floor(map, map%layer_level(k)), k = 1, bins)]
  end subroutine layer_map

end module slick_probes
