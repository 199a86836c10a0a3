!> The hydrostatic split (&sph hydrostatic_split, docs/model.md): the water's pressure at
!> rest P_s, taken out of the pressure sums below the depth D under the water level, and
!> the weight rho_s w g it holds, added to each particle instead. With the whole
!> hydrostatic pressure in the sums, a particle's buoyancy is the sum's error on that
!> pressure times the particles' disorder, which at the circular slick's axis was twice
!> the buoyancy itself (docs/model.md, the hydrostatic split); split off, it is exact
!> wherever the particles
!> lie.
!>
!> The split's share w of the gradient is a smoothstep in the depth d below the level,
!> from 0 at D/3 to 1 at D: split up to the level, the surface oil expanded. P_s is the
!> Tait fluid at rest, dP/dd = rho(P) w g_rest: with d_w the integral of w over the depth,
!> X = 1 + (1 - 1/gamma) rho0 g_rest d_w / B gives rho_s = rho0 X^(1/(gamma-1)) and
!> P_s = B (X rho_s/rho0 - 1) (gamma = 1: rho_s = rho0 exp(rho0 g_rest d_w / B),
!> P_s = B (rho_s/rho0 - 1)). g_rest, the gravity under which the lattice at rest
!> balances the sums (slick_scene::rest_gravity), with g in the weight: the sum of the
!> rest, M times (rho - rho_s w) g_rest on the lattice, and the weight add up to rho g, so
!> the fluid at rest starts in balance as without the split.
!>
!> Every particle needs P_s and the weight at its height every step, and the closed form
!> takes a power, about half the split's cost (docs/performance.md), so the time loop
!> reads them from a table in depth built once: cubic Hermite, on nodes that include D/3
!> and D (where w's derivatives jump), with the exact slopes, down past the lowest
!> particle (beyond it, where no particle of a sound run goes, the last node's tangent).
module slick_hydrostatic_split
  use slick_kinds, only: dp, wp
  implicit none
  private
  public :: split_water, rest_column, tabulate_rest_column, rest_state, exact_rest_state

  !> The table's largest node spacing, m: cubic Hermite's error goes as its fourth power,
  !> and at 0.5 mm the table is the closed form to 1e-11 of its largest P_s and weight
  !> (tests/test_phases.py), round-off in double precision.
  real(dp), parameter :: largest_spacing = 5.0e-4_dp

  !> What the rest state is made of: the split's depth, the water (the phase table's row)
  !> and the two gravities.
  type :: split_water
    real(dp) :: depth = 0.0_dp          !< m, D
    real(dp) :: rest_density = 0.0_dp   !< kg/m3
    real(dp) :: b = 0.0_dp              !< Pa, Tait's B
    real(dp) :: gamma = 7.0_dp          !< Tait's exponent
    real(dp) :: rest_gravity = 0.0_dp   !< m/s2, under which P_s is taken
    real(dp) :: gravity = 0.0_dp        !< m/s2, of the weight
  end type split_water

  !> The rest state of the water under the split, tabulated in depth.
  type :: rest_column
    real(dp) :: depth = 0.0_dp          !< m, D; 0 = no split
    real(dp) :: level = 0.0_dp          !< m, y of the water level
    real(dp) :: top = 0.0_dp            !< m, D/3: no split above
    real(dp) :: spacing = 1.0_dp        !< m, between nodes
    !> At the nodes d = top + (k - 1) spacing: P_s (Pa), the weight rho_s w g (N/m3), and
    !> their slopes in depth times the spacing (Hermite's form).
    real(dp), allocatable :: pressure(:), pressure_slope(:), weight(:), weight_slope(:)
  end type rest_column

contains

  !> The table of `water`'s split under the level `level` (m), down past `deepest` (m,
  !> the y of the lowest particle).
  pure function tabulate_rest_column(water, level, deepest) result(column)
    type(split_water), intent(in) :: water
    real(dp), intent(in) :: level, deepest
    type(rest_column) :: column
    integer :: blend_intervals, nodes, k
    real(dp) :: d, rho_s, share, share_slope, sound2
    column%depth = water%depth
    column%level = level
    column%top = water%depth / 3.0_dp
    blend_intervals = ceiling((water%depth - column%top) / largest_spacing)
    column%spacing = (water%depth - column%top) / blend_intervals
    nodes = max(blend_intervals, ceiling((level - deepest - column%top) / column%spacing)) + 2
    allocate (column%pressure(nodes), column%pressure_slope(nodes), column%weight(nodes), &
              column%weight_slope(nodes))
    do k = 1, nodes
      d = column%top + (k - 1) * column%spacing
      call exact_state(water, d, column%pressure(k), rho_s, share, share_slope)
      column%weight(k) = rho_s * share * water%gravity
      ! dP/dd = rho_s w g_rest; drho_s/dd = (dP/dd) / c^2, c^2 = dP/drho at rho_s.
      sound2 = water%b * water%gamma / water%rest_density &
               * (rho_s / water%rest_density)**(water%gamma - 1.0_dp)
      column%pressure_slope(k) = rho_s * share * water%rest_gravity * column%spacing
      column%weight_slope(k) = (rho_s * share * water%rest_gravity / sound2 * share &
                                + rho_s * share_slope) * water%gravity * column%spacing
    end do
  end function tabulate_rest_column

  !> P_s (Pa) and the weight rho_s w g (N/m3) at height y (m), from the table.
  pure subroutine rest_state(column, y, pressure, weight)
    type(rest_column), intent(in) :: column
    real(dp), intent(in) :: y
    real(wp), intent(out) :: pressure, weight
    real(dp) :: position, s, h00, h10, h01, h11
    integer :: k, last
    pressure = 0.0_wp
    weight = 0.0_wp
    position = (column%level - y - column%top) / column%spacing
    if (position <= 0.0_dp) return
    last = size(column%pressure)
    if (position >= last - 1) then
      s = position - (last - 1)
      pressure = real(column%pressure(last) + s * column%pressure_slope(last), wp)
      weight = real(column%weight(last) + s * column%weight_slope(last), wp)
      return
    end if
    k = int(position) + 1
    s = position - (k - 1)
    h00 = (1.0_dp + 2.0_dp * s) * (1.0_dp - s)**2
    h10 = s * (1.0_dp - s)**2
    h01 = s * s * (3.0_dp - 2.0_dp * s)
    h11 = s * s * (s - 1.0_dp)
    pressure = real(h00 * column%pressure(k) + h10 * column%pressure_slope(k) &
                    + h01 * column%pressure(k + 1) + h11 * column%pressure_slope(k + 1), wp)
    weight = real(h00 * column%weight(k) + h10 * column%weight_slope(k) &
                  + h01 * column%weight(k + 1) + h11 * column%weight_slope(k + 1), wp)
  end subroutine rest_state

  !> P_s (Pa) and the weight (N/m3) of `water`'s split at `depth` (m) below the level, in
  !> closed form: what the table holds.
  pure subroutine exact_rest_state(water, depth, pressure, weight)
    type(split_water), intent(in) :: water
    real(dp), intent(in) :: depth
    real(dp), intent(out) :: pressure, weight
    real(dp) :: rho_s, share, share_slope
    call exact_state(water, depth, pressure, rho_s, share, share_slope)
    weight = rho_s * share * water%gravity
  end subroutine exact_rest_state

  !> At `depth` (m): P_s (Pa), rho_s (kg/m3), the share w and its slope dw/dd (1/m).
  pure subroutine exact_state(water, depth, pressure, rho_s, share, share_slope)
    type(split_water), intent(in) :: water
    real(dp), intent(in) :: depth
    real(dp), intent(out) :: pressure, rho_s, share, share_slope
    real(dp) :: top, blend, t, carried, x, relative
    pressure = 0.0_dp
    rho_s = water%rest_density
    share = 0.0_dp
    share_slope = 0.0_dp
    top = water%depth / 3.0_dp
    if (depth <= top) return
    blend = water%depth - top
    t = min((depth - top) / blend, 1.0_dp)
    share = t * t * (3.0_dp - 2.0_dp * t)
    share_slope = 6.0_dp * t * (1.0_dp - t) / blend
    carried = blend * (t**3 - 0.5_dp * t**4) + max(depth - water%depth, 0.0_dp)
    if (water%gamma == 1.0_dp) then
      relative = exp(water%rest_density * water%rest_gravity * carried / water%b)
      x = 1.0_dp
    else
      x = 1.0_dp + (1.0_dp - 1.0_dp / water%gamma) * water%rest_density &
          * water%rest_gravity * carried / water%b
      relative = x**(1.0_dp / (water%gamma - 1.0_dp))
    end if
    rho_s = water%rest_density * relative
    pressure = water%b * (x * relative - 1.0_dp)
  end subroutine exact_state

end module slick_hydrostatic_split
