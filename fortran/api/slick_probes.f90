!> Test probes, the only module f2py reads for pyslick._probes: the solver's parts one at
!> a time (kernels, neighbour search, collisions, the SPH rates) on arrays given from
!> Python, so that tests can hold them against brute force and analytic values, and the
!> validation's measures can use the solver's own kernel. Arrays cross in double
!> precision and are converted to the build's kinds here. They cross planar sections
!> (dims = 2): an array with a column per dimension is declared with 2 columns, since
!> f2py sizes its arrays from this module alone and does not see dims.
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
  use slick_scene, only: build_model, build_phases, split_water_of, build_level_map
  use slick_threads, only: automatic_thread_count, oversubscription
  use slick_axis, only: split_rings
  use slick_geometry, only: geometry_axisymmetric
  use slick_refinement, only: level_map, refine_particles, coarsen_particles, &
                               follow_layer, layer_floor
  use slick_hydrostatic_split, only: split_water, rest_state, exact_rest_state
  use slick_integrator, only: solver_state, start_solver, current_rates
  implicit none

contains

  !> W and dW/dr of kernel `kind` (1 cubic spline, 2 Wendland C2, 3 Wendland C4) in `dimensions`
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

  !> Eqs. 7-8 for particles (their fields as the columns of `values`, the layout of
  !> real_field_matrix: field_column names them) against planes through `points` with
  !> normals `normals`; the positions and velocities are returned after it.
  subroutine collide(n, columns, values, planes, points, normals, restitution, radius, &
                     collisions)
    integer(c_int), intent(in) :: n, columns, planes
    real(c_double), intent(inout) :: values(n, columns)
    real(c_double), intent(in) :: points(planes, 2), normals(planes, 2)
    real(c_double), intent(in) :: restitution, radius
    integer(c_int), intent(out) :: collisions
    type(particle_set) :: particles
    type(plane_set) :: set
    integer :: impacts
    call allocate_particles(particles, [int(n)], 1)
    call set_real_field_matrix(particles, values)
    set = make_planes(points, normals)
    call collide_with_planes(set, restitution, radius, particles%pos, particles%vel, impacts)
    call real_field_matrix(particles, values)
    collisions = impacts
  end subroutine collide

  !> Rates of Eqs. 1, 2, 5 and 6 for given particles under the model and phases of a case
  !> file, by the time step's own path (slick_integrator's current_rates: the pairs,
  !> kernels, Eq. 4, the equation of state, the axis's images and the sums, the particles
  !> in cell order, returned in the order given). phase(k) is each particle's row of the
  !> case's phase table (1 the oil; 2 its water, still or moving; 3 the tank's walls with
  !> moving water; 4 the axis's image slots), in blocks of increasing phase. With
  !> renormalise /= 0 the density is first replaced by Eq. 4 (and returned so).
  !> The particles' fields are the columns of `values` (real_field_matrix's layout), their
  !> pressure and density returned there; `rates` holds d rho/dt, the acceleration's dims
  !> components, dh/dt and the particle shifting's drift's dims components (zero for
  !> fixed particles, and the drift without shifting).
  subroutine sph_rates(path, n, columns, phase, renormalise, values, rates, status, message)
    character(len=*), intent(in) :: path
    integer(c_int), intent(in) :: n, columns, phase(n), renormalise
    real(c_double), intent(inout) :: values(n, columns)
    real(c_double), intent(out) :: rates(n, 2 + 2 + 2)   ! (dims = 2, which f2py cannot read)
    integer(c_int), intent(out) :: status
    character(len=512), intent(out) :: message
    type(case_config) :: case
    type(solver_state) :: state
    integer :: code, p, counts(max_phases), m, given
    real(dp) :: laid(n, columns)

    rates = 0.0_dp
    call read_case(path, path, case, code, message)
    status = code
    if (code /= status_ok) return
    state%phases = build_phases(case)
    state%model = build_model(case, state%phases)
    state%levels = build_level_map(case, state%phases)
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
      call set_real_field_matrix(particles, values)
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
    call real_field_matrix(state%particles, laid)
    associate (particles => state%particles, solver_rates => state%rates)
      ! Back to the order given: each particle's id is its place there.
      do m = 1, n
        given = particles%id(m)
        values(given, :) = laid(m, :)
        if (m > particles%moving) cycle
        rates(given, :dims + 2) = [real(solver_rates%density(m), dp), &
                                   real(solver_rates%acceleration(m, :), dp), &
                                   real(solver_rates%smoothing_length(m), dp)]
        if (allocated(solver_rates%shift)) rates(given, dims + 3:) = &
          real(solver_rates%shift(m, :), dp)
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

  !> The circular slick's splitting (slick_axis): oil particles (phase 1, their fields
  !> the columns of `values`, real_field_matrix's layout), the axis at x = axis; those
  !> whose meridian area exceeds two cells of `spacing` (m, the particles' level 0) are
  !> split. Returns the `grown` particles' fields in the same layout and their ids (room
  !> for 2n).
  subroutine ring_split(n, columns, values, axis, spacing, grown, laid, id)
    integer(c_int), intent(in) :: n, columns
    real(c_double), intent(in) :: values(n, columns), axis, spacing
    integer(c_int), intent(out) :: grown, id(2 * n)
    real(c_double), intent(out) :: laid(2 * n, columns)
    type(particle_set) :: particles
    type(level_map) :: map
    integer :: splits
    call allocate_particles(particles, [int(n)], 1)
    call set_real_field_matrix(particles, values)
    map%spacing = real(spacing, dp)
    map%axis_x = real(axis, dp)
    call split_rings(particles, 1, 1, map, splits)
    grown = particles%count
    call real_field_matrix(particles, laid)
    id = 0
    id(1:grown) = particles%id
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
  !> Returns every field of the new layout and each of its particles' phase and id (the
  !> columns of `labels`).
  subroutine field_remap(phases, counts, moving_phases, halves, permute, n, columns, values, &
                         m, source, laid, labels)
    integer(c_int), intent(in) :: phases, counts(phases), moving_phases, halves, permute, n, &
                                  columns, m, source(m)
    real(c_double), intent(in) :: values(n, columns)
    real(c_double), intent(out) :: laid(m, columns)
    integer(c_int), intent(out) :: labels(m, 2)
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
    labels(:, 1) = particles%phase
    labels(:, 2) = particles%id
  end subroutine field_remap

  !> The levels' splitting or, with `coarsen`, merging (slick_refinement) of water
  !> particles (phase 1, their fields the columns of `values`, real_field_matrix's
  !> layout) of levels `level`, the finest spacing `spacing`, and levels whose floors are
  !> `floor_height` (m, coarsest last, 0): those above their level's band are split, or
  !> those below it merged 4 at a time. Returns the particles after it (`counts(1)` of
  !> them, room for 4n: their fields in the same layout, their levels and ids the columns
  !> of `labels`), the merges (counts(2)) and the kinetic energy they took (J per m).
  !> mode(1) /= 0: merge (else split); mode(2) /= 0: the particles are rings about the
  !> axis x = 0.
  subroutine level_change(n, columns, values, level, spacing, levels, floor_height, mode, &
                          laid, labels, counts, energy_lost)
    integer(c_int), intent(in) :: n, columns, levels, level(n), mode(2)
    real(c_double), intent(in) :: values(n, columns), spacing, floor_height(levels)
    real(c_double), intent(out) :: laid(4 * n, columns), energy_lost
    integer(c_int), intent(out) :: labels(4 * n, 2), counts(2)
    type(particle_set) :: particles
    type(level_map) :: map
    integer :: changes
    real(dp) :: lost
    call allocate_particles(particles, [int(n)], 1)
    call set_real_field_matrix(particles, values)
    particles%level = int(level)
    map%levels = int(levels)
    map%phase = 1
    map%spacing = real(spacing, dp)
    if (mode(2) /= 0) map%geometry = geometry_axisymmetric
    allocate (map%floor_height(0:levels - 1, 2))
    map%floor_height(:, 1) = real(floor_height, dp)
    map%floor_height(:, 2) = real(floor_height, dp)
    map%support_ratio = 2.0_dp * real(particles%smoothing_length(1) &
                                      / (spacing * 2.0_dp**level(1)), dp)
    counts(2) = 0
    energy_lost = 0
    if (mode(1) /= 0) then
      call coarsen_particles(particles, 1, 1, map, changes, lost)
      counts(2) = changes
      energy_lost = lost
    else
      call refine_particles(particles, 1, 1, map, changes)
    end if
    counts(1) = particles%count
    call real_field_matrix(particles, laid)
    labels = 0
    labels(1:particles%count, 1) = particles%level
    labels(1:particles%count, 2) = particles%id
  end subroutine level_change

  !> The layer criterion's map (slick_refinement::follow_layer) of oil particles at `pos`
  !> (m) of levels `level`: level 0's spacing `spacing`, particle_spacing's level `base`,
  !> N `layer_particles`, the water's surface at rest `surface` (m), the support's ratio
  !> to the spacing, the slick's centre, and bins of equal width between `edges` (m).
  !> Returns each bin's level and the height above which its water takes that level
  !> (huge where the bin is not refined), the columns of `bin_map`.
  subroutine layer_map(n, pos, level, spacing, base, layer_particles, surface, &
                       support_ratio, centre, bins, edges, bin_map)
    integer(c_int), intent(in) :: n, level(n), base, layer_particles, bins
    real(c_double), intent(in) :: pos(n, 2), spacing, surface, support_ratio, centre, &
                                  edges(bins + 1)
    real(c_double), intent(out) :: bin_map(bins, 2)
    type(particle_set) :: particles
    type(level_map) :: map
    integer :: k
    call allocate_particles(particles, [int(n)], 1)
    particles%pos = real(pos, hp)
    particles%level = int(level)
    map%levels = int(base) + 1
    map%base = int(base)
    map%spacing = real(spacing, dp)
    map%oil_phase = 1
    map%layer_particles = int(layer_particles)
    map%surface = real(surface, dp)
    map%support_ratio = real(support_ratio, dp)
    map%centre = real(centre, dp)
    map%layer_low = real(edges(1), dp)
    map%layer_width = real((edges(bins + 1) - edges(1)) / bins, dp)
    allocate (map%layer_level(bins))
    call follow_layer(map, particles)
    bin_map(:, 1) = map%layer_level
    bin_map(:, 2) = huge(1.0_c_double)
    do k = 1, bins
      if (map%layer_level(k) < base) bin_map(k, 2) = layer_floor(map, map%layer_level(k))
    end do
  end subroutine layer_map

end module slick_probes
