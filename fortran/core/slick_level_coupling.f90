!> The pressure sum where levels of resolution meet.
!>
!> The pressure sums are antisymmetric in the pair (Eq. 2's -m_b (P_a/rho_a^2 + P_b/rho_b^2)
!> grad_a W_ab and its interface and wall forms), so a uniform pressure P acts on
!> particle a as -2 P/rho_a E_a, E_a = sum_b V_b grad_a W_ab (all its partners, fluid or
!> wall). On one lattice E_a is zero inside the fluid. Where two lattices of different
!> spacing meet it is not (the kernels of h_ab = (h_a + h_b)/2 do not tile), and the
!> water's pressure there (3 kPa at 0.3 m) drives the particles at tens of m/s2
!> (docs/model.md, "Levels of resolution"). For the particles that have a partner of
!> another level, and only those, the sum's response to the smooth pressure around a,
!> P_ref,a (less the hydrostatic split's rest pressure, which the sums leave out), is
!> taken back out: the pressure term becomes -sum_b V_b ((P_a - P_ref,a) + (P_b -
!> P_ref,a)) grad_a W_ab / rho_a (to rho_b/rho_a), which a pressure uniform around a
!> does not move, however the particles lie (Hu et al. 2017 couple their levels with
!> consistent operators alike). It is not antisymmetric in the pair: the momentum it
!> adds is measured (docs/validation.md).
!>
!> The same response, taken out of every moving particle's sum (`couple_everywhere`, &sph
!> pressure_reference = 'local_mean', experimental): on particles in flow E_a is not zero
!> inside the fluid either, and the background pressure times it holds the particles in
!> place like a solid's yield, against a heavy oil's small driving pressure Delta rho_w
!> g h. Taken out, the heavy oil spreads, but water at rest is stirred, since the same
!> response keeps the particles ordered (docs/model.md, the pressure sum against a local
!> reference).
!>
!> With the layer criterion or everywhere (`uncoupled_surface`), particles at a free
!> surface are left as they are: their partners' first moment |E_a| h_a is about 0.6 in a
!> lattice's surface row (the support cut off), 0.05-0.12 where two lattices meet inside
!> the fluid, and above `surface_moment` the sum's response is the surface's own. The
!> layer criterion's split layer is the free surface: coupled there, the split nose of
!> the floating slick at dx = 0.08 m lost its surface pressure and the run stopped at
!> 1.0 s. The bands by depth meet a free surface only where water rises through one, and
!> couple it: left out, the floating slick's front's Froude number fell 10 %
!> (docs/model.md, the pressure sum where levels meet).
!>
!> The particles and their pairs are found at each build of the neighbour list; each
!> such particle then sums its own pairs in a fixed order, so any thread count gives the
!> same bits.
module slick_level_coupling
  use slick_kinds, only: hp, wp, dims
  use slick_phases, only: interaction_count
  use slick_neighbours, only: pair_list
  implicit none
  private
  public :: level_coupling, couple_levels
  public :: couple_nowhere, couple_across_levels, couple_everywhere

  !> The coupling's scopes: which moving particles it couples.
  integer, parameter :: couple_nowhere = 0, couple_across_levels = 1, couple_everywhere = 2

  !> |E_a| h_a above which a particle's support is cut off by a free surface.
  real(hp), parameter :: surface_moment = 0.25_hp

  !> The particles with a partner of another level, and for each its pairs: the
  !> partners of particle particle(c) are entries first(c)..first(c+1)-1, each a pair's
  !> block and place in it and the side of the pair the particle is on (+1 its first,
  !> -1 its second).
  type :: level_coupling
    integer :: built_at = -1                       !< pairs%builds it was found for
    integer, allocatable :: particle(:), first(:)
    integer, allocatable :: kind(:), index(:), side(:)
  end type level_coupling

contains

  !> Add to the pressure part of the acceleration (pressure_force, one column per
  !> particle) of every particle
  !> that has a partner of another level 2 P_ref,a/rho_a E_a; find those particles
  !> first when the pairs are new. P_ref,a is the Shepard mean of P - P_s over a's moving
  !> partners: the smooth part of the pressure around a, whose response the sum loses,
  !> while a partner closer (denser, at a higher pressure) than the mean still pushes a
  !> away as in the sum (with P_ref = P_a, the difference form, nothing did, and the
  !> particles at a boundary in flow paired up). `p_rho2` is (P - P_s)/rho^2; the first
  !> `moving` particles move (only they are coupled: a fixed partner receives nothing);
  !> with `uncoupled_surface`, particles at a free surface are not (the module's head).
  !> Inside a parallel region: each coupled particle sums its own pairs in their order,
  !> so any thread count gives the same bits.
  subroutine couple_levels(coupling, scope, pairs, level, moving, volume, density, p_rho2, &
                           uncoupled_surface, smoothing_length, pressure_force)
    type(level_coupling), intent(inout) :: coupling
    integer, intent(in) :: scope
    type(pair_list), intent(in) :: pairs
    integer, intent(in) :: level(:), moving
    real(wp), intent(in) :: volume(:), density(:), p_rho2(:), smoothing_length(:)
    logical, intent(in) :: uncoupled_surface
    real(hp), intent(inout) :: pressure_force(:, :)
    integer :: c, e, k, a, b
    real(hp) :: zeroth(dims), mean(2)
    !$omp single
    if (coupling%built_at /= pairs%builds) call find_coupled(coupling, scope, pairs, level, &
                                                            moving)
    !$omp end single
    !$omp do schedule(static)
    do c = 1, size(coupling%particle)
      a = coupling%particle(c)
      zeroth = 0.0_hp
      mean = 0.0_hp
      do e = coupling%first(c), coupling%first(c + 1) - 1
        associate (block => pairs%block(coupling%kind(e)))
          k = coupling%index(e)
          b = merge(block%j(k), block%i(k), coupling%side(e) > 0)
          zeroth = zeroth + coupling%side(e) * volume(b) * block%sep(k, :) * block%gradient(k)
          if (b <= moving) mean = mean + volume(b) * block%w(k) &
                                  * [real(p_rho2(b), hp) * density(b)**2, 1.0_hp]
        end associate
      end do
      if (uncoupled_surface .and. norm2(zeroth) * smoothing_length(a) > surface_moment) cycle
      if (mean(2) > 0.0_hp) pressure_force(:, a) = pressure_force(:, a) &
        + 2.0_hp * mean(1) / (mean(2) * density(a)) * zeroth
    end do
    !$omp end do
  end subroutine couple_levels

  !> The moving particles the scope couples (with a partner of another level, or with any
  !> partner), in index order, and each one's pairs in the order of the blocks.
  subroutine find_coupled(coupling, scope, pairs, level, moving)
    type(level_coupling), intent(inout) :: coupling
    integer, intent(in) :: scope
    type(pair_list), intent(in) :: pairs
    integer, intent(in) :: level(:), moving
    ! Allocated, not automatic: this runs on whichever thread takes the single, whose
    ! stack may be small.
    logical, allocatable :: coupled(:)
    integer, allocatable :: place(:), count_of(:)
    integer :: kind, k, a, b, n, entries, c
    allocate (coupled(size(level)), place(size(level)), count_of(size(level)))
    coupled = .false.
    count_of = 0
    do kind = 1, interaction_count
      associate (block => pairs%block(kind))
        do k = 1, block%count
          a = block%i(k)
          b = block%j(k)
          if (scope == couple_across_levels .and. level(a) == level(b)) cycle
          if (a <= moving) coupled(a) = .true.
          if (b <= moving) coupled(b) = .true.
        end do
      end associate
    end do
    do kind = 1, interaction_count
      associate (block => pairs%block(kind))
        do k = 1, block%count
          if (coupled(block%i(k))) count_of(block%i(k)) = count_of(block%i(k)) + 1
          if (coupled(block%j(k))) count_of(block%j(k)) = count_of(block%j(k)) + 1
        end do
      end associate
    end do
    n = count(coupled)
    entries = sum(count_of)
    if (allocated(coupling%particle)) deallocate (coupling%particle, coupling%first, &
                                                  coupling%kind, coupling%index, coupling%side)
    allocate (coupling%particle(n), coupling%first(n + 1), coupling%kind(entries), &
              coupling%index(entries), coupling%side(entries))
    coupling%particle = pack([(a, a = 1, size(level))], coupled)
    coupling%first(1) = 1
    do c = 1, n
      place(coupling%particle(c)) = coupling%first(c)
      coupling%first(c + 1) = coupling%first(c) + count_of(coupling%particle(c))
    end do
    do kind = 1, interaction_count
      associate (block => pairs%block(kind))
        do k = 1, block%count
          call enter(block%i(k), 1)
          call enter(block%j(k), -1)
        end do
      end associate
    end do
    coupling%built_at = pairs%builds

  contains

    subroutine enter(particle, side)
      integer, intent(in) :: particle, side
      if (.not. coupled(particle)) return
      coupling%kind(place(particle)) = kind
      coupling%index(place(particle)) = k
      coupling%side(place(particle)) = side
      place(particle) = place(particle) + 1
    end subroutine enter

  end subroutine find_coupled

end module slick_level_coupling
