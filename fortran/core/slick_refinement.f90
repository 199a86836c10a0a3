!> Particles of several spacings: the levels of resolution of a scene, and the splitting
!> of a particle into smaller ones.
!>
!> Level k has the spacing s = finest_spacing 2^k (level 0 the finest; the scene is laid
!> at particle_spacing, the level `base` of the map): a particle of level k stands for a
!> square cell of that side, its mass the cell's (rho s^dims) and its h smoothing_ratio
!> s. Where each level belongs is a map (`level_map`): the moving water is laid in bands
!> of height, the finest at the top (where the oil, its interface and the free surface
!> are) and each coarser one below the last, deeper under the column than beyond it;
!> the layer criterion refines, below base, the bins in x where the oil layer is thin
!> (`follow_layer`), its oil and the water under it. A particle found above its band
!> (water that rises towards the slick) is split into 2^dims particles of the next
!> finer level on the square stencil of its
!> cell (Vacondio et al. 2013's square pattern without a centre particle: the daughters
!> stand where the finer lattice has its particles), each with its share of the mass by
!> its measure (slick_geometry: 1/2^dims in a planar section, in proportion to its radius
!> on rings), h halved, and its mother's velocity, density and pressure. Mass and
!> momentum are kept exactly (to round-off), and so is the kinetic energy.
!>
!> A particle found below its band (water that sinks away from the slick) is merged with
!> the 2^dims - 1 nearest particles of its level that are below their bands too, into
!> one particle of the next coarser level (Vacondio et al. 2016's coalescing, 2^dims
!> at a time so that the merged particle has the coarser level's mass): mass, momentum
!> and volume kept, the merged particle at the section's centre of mass (the particle
!> table's `centre` rule) with its momentum's velocity, h twice the group's
!> mass-weighted mean. The kinetic energy of the members' motion about that mean is
!> lost, and counted. A particle merges only
!> where a support of the coarser level up and to either side is still below its band
!> (`below_band`).
!>
!> Which particles to split is a criterion's (a pure function that marks them:
!> finer_than_theirs here, grown_rings in slick_axis), how is a stencil's
!> (split_into_finer_level here, split_in_height there); refine_particles and
!> slick_axis's split_rings pair them, and slick_integrator's rearrange_particles calls
!> those and keeps the counts. `split_particles` is every
!> stencil's layout: the copies of a split particle stand at the end of its phase's
!> range and take new ids; the stencil then makes each copy the daughter it is.
module slick_refinement
  use slick_kinds, only: dp, hp, wp, dims
  use slick_particles, only: particle_set, remap_particles, merge_particles
  use slick_geometry, only: geometry_planar, section_measure
  implicit none
  private
  public :: level_map, level_spacing, target_level, split_particles
  public :: refine_particles, coarsen_particles, follow_layer, layer_floor

  !> Where each level belongs. Level k has the spacing `spacing` 2^k; the scene is laid
  !> at level `base` (particle_spacing) and the coarser ones, the levels below base
  !> those the layer criterion may refine to. A water particle at (x, y) belongs to band
  !> level k (k >= base) where floor(k) <= y < floor(k - 1), the floors those of the
  !> column's region (near_low <= x < near_high) or of the water beyond it; where the
  !> layer criterion is on (layer_particles > 0), an oil particle belongs to its bin's
  !> layer level, and a water particle under a refined bin to each level from the bin's
  !> to base above that level's floor (layer_floor), if finer than its band's. One
  !> level: uniform spacing, no refinement.
  type :: level_map
    integer :: levels = 1                      !< levels 0..levels - 1
    integer :: base = 0                        !< the level of particle_spacing
    integer :: phase = 0                       !< the phase laid in levels (the water)
    !> What a particle stands for (slick_geometry) and the axis's x (m): a split shares
    !> its mass out by its daughters' measures, a merge keeps the section's mass.
    integer :: geometry = geometry_planar
    real(dp) :: axis_x = 0.0_dp
    real(dp) :: spacing = 0.0_dp               !< m, level 0's spacing
    real(dp) :: near_low = 0.0_dp, near_high = 0.0_dp   !< m, the column's region in x
    !> m above the tank bottom, (0:levels - 1, 2): each band level's floor in the
    !> column's region (1) and beyond it (2); the coarsest's is 0 (levels below base
    !> have no band).
    real(dp), allocatable :: floor_height(:, :)
    !> The support's ratio to the spacing (2h/s: the merges' margin below a band).
    real(dp) :: support_ratio = 0.0_dp
    !> The layer criterion: the oil's phase, N (0: off), the water's surface at rest
    !> above the bottom (m), the slick's centre,
    !> and the bins in x (from layer_low, of layer_width, m) with each bin's level, set
    !> by follow_layer.
    integer :: oil_phase = 0
    integer :: layer_particles = 0
    real(dp) :: surface = 0.0_dp
    real(dp) :: centre = 0.0_dp                !< m, the slick's centre in x
    real(dp) :: layer_low = 0.0_dp, layer_width = 1.0_dp
    integer, allocatable :: layer_level(:)
  end type level_map

contains

  !> The spacing of level `level` (m): dx 2^level.
  elemental real(dp) function level_spacing(spacing, level)
    real(dp), intent(in) :: spacing
    integer, intent(in) :: level
    level_spacing = spacing * 2.0_dp**level
  end function level_spacing

  !> The level a water particle at (x, y) belongs to.
  pure integer function target_level(map, x, y)
    type(level_map), intent(in) :: map
    real(dp), intent(in) :: x, y
    integer :: region, bin, level
    region = merge(1, 2, x >= map%near_low .and. x < map%near_high)
    target_level = map%levels - 1
    do while (target_level > map%base)
      if (y < map%floor_height(target_level - 1, region)) exit
      target_level = target_level - 1
    end do
    if (map%layer_particles == 0) return
    ! Under a refined bin, each level from the bin's down to base above its own floor:
    ! one level more at a time with depth.
    bin = layer_bin(map, x)
    do level = map%layer_level(bin), min(map%base, target_level) - 1
      if (y >= layer_floor(map, level)) then
        target_level = level
        return
      end if
    end do
  end function target_level

  !> The height (m above the bottom) above which the water under a bin refined to
  !> `level` takes that level: N + 2h/s spacings of the next coarser level below the
  !> surface at rest, below the thickest layer that level resolves by a support of the
  !> coarser level.
  pure real(dp) function layer_floor(map, level)
    type(level_map), intent(in) :: map
    integer, intent(in) :: level
    layer_floor = map%surface - (map%layer_particles + map%support_ratio) &
                  * level_spacing(map%spacing, level + 1)
  end function layer_floor

  !> The level an oil particle at x belongs to: its bin's layer level (base without the
  !> layer criterion).
  pure integer function oil_level(map, x)
    type(level_map), intent(in) :: map
    real(dp), intent(in) :: x
    oil_level = map%base
    if (map%layer_particles > 0) oil_level = map%layer_level(layer_bin(map, x))
  end function oil_level

  pure integer function layer_bin(map, x)
    type(level_map), intent(in) :: map
    real(dp), intent(in) :: x
    layer_bin = min(max(floor((x - map%layer_low) / map%layer_width) + 1, 1), &
                    size(map%layer_level))
  end function layer_bin

  !> The layer criterion's map from the oil as it stands. In each bin, the oil layer's
  !> thickness t is the height its particles' cells span (a bin the layer only partly
  !> covers is as thick as the layer), and its level the coarsest, from base down to 0,
  !> with at least layer_particles of its spacing across t (base where there is no oil).
  !> Between the centre and the oil's outermost bins no bin is coarser than one nearer
  !> the centre, so that the refined part is the slick's outer part in one piece, its
  !> head with it; beyond the oil each bin is at most one level coarser than the one
  !> before. The water under a refined bin takes each level from the bin's to base
  !> above that level's floor (layer_floor): a depth set by the level alone, so that
  !> the band does not move with each particle's step (with t in it, the water at its
  !> floor was split and merged back and forth, and the merges took 38 J per m by 8 t_f).
  pure subroutine follow_layer(map, particles)
    type(level_map), intent(inout) :: map
    type(particle_set), intent(in) :: particles
    real(dp) :: top(size(map%layer_level)), bottom(size(map%layer_level)), half, y
    integer :: a, b, level, centre, first, last
    top = -huge(1.0_dp)
    bottom = huge(1.0_dp)
    do a = particles%first(map%oil_phase), particles%last(map%oil_phase)
      b = layer_bin(map, real(particles%pos(a, 1), dp))
      half = 0.5_dp * level_spacing(map%spacing, particles%level(a))
      y = real(particles%pos(a, dims), dp)
      top(b) = max(top(b), y + half)
      bottom(b) = min(bottom(b), y - half)
    end do
    do b = 1, size(top)
      level = map%base
      if (top(b) > bottom(b)) then
        do while (level > 0 .and. top(b) - bottom(b) < map%layer_particles &
                  * level_spacing(map%spacing, level))
          level = level - 1
        end do
      end if
      map%layer_level(b) = level
    end do
    first = findloc(top > bottom, .true., dim=1)
    last = findloc(top > bottom, .true., dim=1, back=.true.)
    centre = layer_bin(map, map%centre)
    do b = max(centre + 1, first + 1), last
      map%layer_level(b) = min(map%layer_level(b), map%layer_level(b - 1))
    end do
    do b = min(centre - 1, last - 1), max(first, 1), -1
      map%layer_level(b) = min(map%layer_level(b), map%layer_level(b + 1))
    end do
    do b = 2, size(top)
      map%layer_level(b) = min(map%layer_level(b), map%layer_level(b - 1) + 1)
    end do
    do b = size(top) - 1, 1, -1
      map%layer_level(b) = min(map%layer_level(b), map%layer_level(b + 1) + 1)
    end do
  end subroutine follow_layer

  !> Give each moving particle a with split(a) `copies` copies, at the end of its phase's
  !> range, in order (the moving phases are the first `moving_phases` of `phases`).
  !> Afterwards particle k is a copy of `source(k)`, its `daughter(k)`-th (0 for the
  !> particle itself, which keeps its place and id; the copies take ids past the
  !> largest). The caller makes each copy the daughter it is.
  subroutine split_particles(particles, phases, moving_phases, split, copies, source, &
                             daughter)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: phases, moving_phases, copies
    logical, intent(in) :: split(:)
    integer, allocatable, intent(out) :: source(:), daughter(:)
    integer :: counts(phases), p, a, k, c, next_id
    allocate (source(particles%count + copies * count(split)))
    allocate (daughter(size(source)))
    k = 0
    do p = 1, phases
      counts(p) = particles%last(p) - particles%first(p) + 1
      do a = particles%first(p), particles%last(p)
        k = k + 1
        source(k) = a
        daughter(k) = 0
      end do
      if (p > moving_phases) cycle
      do a = particles%first(p), particles%last(p)
        if (.not. split(a)) cycle
        do c = 1, copies
          k = k + 1
          source(k) = a
          daughter(k) = c
        end do
        counts(p) = counts(p) + copies
      end do
    end do
    next_id = maxval(particles%id)
    call remap_particles(particles, counts, moving_phases, source)
    do k = 1, particles%moving
      if (daughter(k) == 0) cycle
      next_id = next_id + 1
      particles%id(k) = next_id
    end do
  end subroutine split_particles

  !> Split the particles the levels' criteria mark (finer_than_theirs: the criterion) into
  !> the 2^dims particles of the next finer level (split_into_finer_level: the stencil);
  !> `splits` counts the particles split.
  subroutine refine_particles(particles, phases, moving_phases, map, splits)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: phases, moving_phases
    type(level_map), intent(in) :: map
    integer, intent(out) :: splits
    call split_into_finer_level(particles, phases, moving_phases, map, &
                                finer_than_theirs(particles, map), splits)
  end subroutine refine_particles

  !> The levels' criteria, one mark per moving particle: water above its level's band
  !> or in a finer bin of the layer criterion, and oil coarser than its bin's layer
  !> level.
  pure function finer_than_theirs(particles, map) result(split)
    type(particle_set), intent(in) :: particles
    type(level_map), intent(in) :: map
    logical :: split(particles%moving)
    integer :: a
    do a = 1, particles%moving
      associate (x => real(particles%pos(a, 1), dp), y => real(particles%pos(a, dims), dp))
        if (particles%phase(a) == map%phase) then
          split(a) = particles%level(a) > target_level(map, x, y)
        else
          split(a) = particles%phase(a) == map%oil_phase .and. particles%level(a) > oil_level(map, x)
        end if
      end associate
    end do
  end function finer_than_theirs

  !> The split of a particle into the next finer level: each moving particle marked
  !> `split` becomes the 2^dims particles of its cell's square stencil (its quarters in
  !> 2D), in the map's geometry; `splits` counts the particles split.
  subroutine split_into_finer_level(particles, phases, moving_phases, map, split, splits)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: phases, moving_phases
    type(level_map), intent(in) :: map
    logical, intent(in) :: split(:)
    integer, intent(out) :: splits
    integer, allocatable :: source(:), daughter(:)
    integer :: k, d
    real(dp) :: side, mother_measure
    splits = count(split)
    if (splits == 0) return
    call split_particles(particles, phases, moving_phases, split, 2**dims - 1, source, daughter)
    do k = 1, particles%moving
      if (.not. split(source(k))) cycle
      ! Daughter bits: component d of its offset is +s/4 where bit d - 1 is set, else -s/4.
      ! Each daughter's share of the mass is its measure's (a quarter in a planar section;
      ! in proportion to its radius on rings, so each daughter has the same section mass).
      side = level_spacing(map%spacing, particles%level(k))
      mother_measure = section_measure(map%geometry, real(particles%pos(k, 1), dp) - map%axis_x)
      do d = 1, dims
        particles%pos(k, d) = particles%pos(k, d) &
                              + real(merge(0.25_dp, -0.25_dp, btest(daughter(k), d - 1)) * side, hp)
      end do
      particles%mass(k) = real(real(particles%mass(k), dp) * section_measure(map%geometry, &
        real(particles%pos(k, 1), dp) - map%axis_x) / (2**dims * mother_measure), wp)
      particles%smoothing_length(k) = 0.5_wp * particles%smoothing_length(k)
      if (allocated(particles%smoothing_length_half)) &
        particles%smoothing_length_half(k) = 0.5_wp * particles%smoothing_length_half(k)
      particles%level(k) = particles%level(k) - 1
    end do
  end subroutine split_into_finer_level

  !> Merge the moving particles of the map's phase that stand below their level's band,
  !> 2^dims at a time, each into one particle of the next coarser level (the module's
  !> head tells how). `merges` counts the particles made (each from 2^dims);
  !> `energy_lost` is the kinetic energy the merges took (J, per m of section in 2D).
  !> Groups form in the particles' order, so the result is the same for any thread count.
  subroutine coarsen_particles(particles, phases, moving_phases, map, merges, energy_lost)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: phases, moving_phases
    type(level_map), intent(in) :: map
    integer, intent(out) :: merges
    real(dp), intent(out) :: energy_lost
    logical :: candidate(particles%moving), removed(particles%count)
    integer, allocatable :: groups(:, :), source(:)
    integer :: level, counts(phases), p, a, k, g
    merges = 0
    energy_lost = 0.0_dp
    do a = 1, particles%moving
      candidate(a) = particles%phase(a) == map%phase .and. particles%level(a) < map%levels - 1
      if (candidate(a)) candidate(a) = below_band(map, real(particles%pos(a, 1), dp), &
        real(particles%pos(a, dims), dp), particles%level(a))
    end do
    if (count(candidate) < 2**dims) return
    removed = .false.
    do level = 0, map%levels - 2
      call group_level(particles, map, candidate .and. particles%level(1:particles%moving) &
                       == level, level, groups)
      do g = 1, size(groups, 2)
        call merge_group(groups(:, g))
        removed(groups(2:, g)) = .true.
      end do
      merges = merges + size(groups, 2)
    end do
    if (merges == 0) return
    allocate (source(particles%count - count(removed)))
    k = 0
    do p = 1, phases
      counts(p) = count(.not. removed(particles%first(p):particles%last(p)))
      do a = particles%first(p), particles%last(p)
        if (removed(a)) cycle
        k = k + 1
        source(k) = a
      end do
    end do
    call remap_particles(particles, counts, moving_phases, source)

  contains

    !> Put the group's merged state into its first member (merge_particles: each field
    !> by its rule in the particle table), one level coarser; the kinetic energy the
    !> merge takes, sum m_i v_i^2 / 2 - m v^2 / 2, counted.
    subroutine merge_group(members)
      integer, intent(in) :: members(:)
      real(dp) :: mass(size(members)), total, momentum(dims)
      integer :: d
      mass = real(particles%mass(members), dp)
      total = sum(mass)
      energy_lost = energy_lost + 0.5_dp * sum(mass * sum(real(particles%vel(members, :), &
                                                              dp)**2, dim=2))
      do d = 1, dims
        momentum(d) = sum(mass * real(particles%vel(members, d), dp))
      end do
      energy_lost = energy_lost - 0.5_dp * sum(momentum**2) / total
      call merge_particles(particles, members, section_measure(map%geometry, &
        real(particles%pos(members, 1), dp) - map%axis_x))
    end subroutine merge_group

  end subroutine coarsen_particles

  !> The groups of 2^dims particles of `level` among the moving particles marked
  !> `eligible`: in the particles' order, each eligible particle not yet grouped with its
  !> 2^dims - 1 nearest ungrouped eligible ones within one spacing of the next coarser
  !> level (ties by place), where the group's centre of mass is below its band too.
  !> groups(:, g) names the members, the first the particle that gathers them.
  subroutine group_level(particles, map, eligible, level, groups)
    type(particle_set), intent(in) :: particles
    type(level_map), intent(in) :: map
    logical, intent(in) :: eligible(:)
    integer, intent(in) :: level
    integer, allocatable, intent(out) :: groups(:, :)
    integer, parameter :: group_size = 2**dims
    logical :: free(size(eligible))
    real(dp) :: cell, origin(dims), centre(dims), mass(group_size)
    integer, allocatable :: head(:), next(:), cell_of(:, :), found_groups(:, :)
    integer :: cells(dims), members(group_size), a, b, d, found, n
    free = eligible
    n = 0
    allocate (found_groups(group_size, count(free) / group_size))
    if (size(found_groups, 2) > 0) then
      cell = level_spacing(map%spacing, level + 1)
      do d = 1, dims
        origin(d) = minval(real(particles%pos(1:size(free), d), dp), mask=free)
        cells(d) = floor((maxval(real(particles%pos(1:size(free), d), dp), mask=free) &
                          - origin(d)) / cell) + 1
      end do
      allocate (head(product(cells)), next(size(free)), cell_of(dims, size(free)))
      head = 0
      next = 0
      do a = size(free), 1, -1
        if (.not. free(a)) cycle
        cell_of(:, a) = min(floor((real(particles%pos(a, :), dp) - origin) / cell), cells - 1)
        b = flat(cell_of(:, a))
        next(a) = head(b)
        head(b) = a
      end do
      do a = 1, size(free)
        if (.not. free(a)) cycle
        call nearest_partners(a)
        if (found < group_size - 1) cycle
        members(1) = a
        mass = real(particles%mass(members), dp)
        do d = 1, dims
          centre(d) = sum(mass * real(particles%pos(members, d), dp)) / sum(mass)
        end do
        if (.not. below_band(map, centre(1), centre(dims), level)) cycle
        free(members) = .false.
        n = n + 1
        found_groups(:, n) = members
      end do
    end if
    groups = found_groups(:, 1:n)

  contains

    !> The place in head of the cell with components c (each from 0).
    pure integer function flat(c)
      integer, intent(in) :: c(dims)
      integer :: d, stride
      flat = 1 + c(1)
      stride = 1
      do d = 2, dims
        stride = stride * cells(d - 1)
        flat = flat + stride * c(d)
      end do
    end function flat

    !> The group_size - 1 nearest free particles to a within one cell, in order of
    !> distance, then place, into members(2:); `found` counts them.
    subroutine nearest_partners(a)
      integer, intent(in) :: a
      real(dp) :: distance(group_size - 1), r
      integer :: c(dims), i, j, b, slot
      found = 0
      members(2:) = 0
      distance = huge(1.0_dp)
      do j = max(cell_of(dims, a) - 1, 0), min(cell_of(dims, a) + 1, cells(dims) - 1)
        do i = max(cell_of(1, a) - 1, 0), min(cell_of(1, a) + 1, cells(1) - 1)
          c(1) = i
          c(dims) = j
          b = head(flat(c))
          do while (b > 0)
            if (b /= a .and. free(b)) then
              r = norm2(real(particles%pos(b, :), dp) - real(particles%pos(a, :), dp))
              slot = count(distance < r .or. (distance == r .and. members(2:) < b)) + 1
              if (r < cell .and. slot <= group_size - 1) then
                distance(slot + 1:) = distance(slot:group_size - 2)
                members(slot + 2:) = members(slot + 1:group_size - 1)
                distance(slot) = r
                members(slot + 1) = b
                found = min(found + 1, group_size - 1)
              end if
            end if
            b = next(b)
          end do
        end do
      end do
    end subroutine nearest_partners

  end subroutine group_level

  !> Whether a particle of level `level` at (x, y) stands below its band by a support of
  !> the next coarser level, up and to either side: where a merge is not undone by the
  !> next split, nor repeated by water that moves up and down about a floor (with one
  !> coarser spacing, the floating slick at dx = 0.02 m merged 295 times by 5 t_f and
  !> the merges took 6.6 J per m; with a support, 138 times and 1.0 J).
  pure logical function below_band(map, x, y, level)
    type(level_map), intent(in) :: map
    real(dp), intent(in) :: x, y
    integer, intent(in) :: level
    real(dp) :: s
    s = map%support_ratio * level_spacing(map%spacing, level + 1)
    below_band = min(target_level(map, x - s, y + s), target_level(map, x, y + s), &
                     target_level(map, x + s, y + s)) > level
  end function below_band

end module slick_refinement
