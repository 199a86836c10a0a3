!> Fay's spreading laws for an oil slick on calm water (Fay 1969, 1971): the one place
!> they are written; pyslick.fay calls these through slick_api.
!>
!> The axisymmetric laws give the radius r of a circular slick of volume V (m3); the
!> one-dimensional ("linear") laws the half-length l of a slick of area A per metre of
!> width (m2). delta = (rho_w - rho_o) / rho_w, g in m/s2, nu the water's kinematic
!> viscosity in m2/s, sigma the net spreading coefficient in N/m, t in s.
module slick_fay
  use slick_kinds, only: dp, pi
  implicit none
  private
  public :: law_gravity_inertial, law_gravity_viscous, law_surface_tension, law_count
  public :: fay_coefficient, fay_radius, inertial_viscous_transition
  public :: viscous_tension_transition, cylinder_volume, paper_fay_diameter
  public :: planar_fay_diameter

  integer, parameter :: law_gravity_inertial = 1
  integer, parameter :: law_gravity_viscous = 2
  integer, parameter :: law_surface_tension = 3
  integer, parameter :: law_count = 3
  !> Fay (1971): k1, k2, k3, axisymmetric (row 1) and one-dimensional (row 2).
  real(dp), parameter :: coefficients(2, law_count) = reshape( &
    [1.14_dp, 1.5_dp, 1.45_dp, 1.5_dp, 2.30_dp, 1.33_dp], [2, law_count])

contains

  pure real(dp) function fay_coefficient(law, axisymmetric)
    integer, intent(in) :: law
    logical, intent(in) :: axisymmetric
    fay_coefficient = coefficients(merge(1, 2, axisymmetric), law)
  end function fay_coefficient

  !> Radius (axisymmetric) or half-length (one-dimensional) of law `law` at time t, in m.
  !> `amount` is V (m3) or A (m2 per m).
  elemental real(dp) function fay_radius(law, axisymmetric, t, amount, delta, g, nu, sigma, &
                                         water_density) result(r)
    integer, intent(in) :: law
    logical, intent(in) :: axisymmetric
    real(dp), intent(in) :: t, amount, delta, g, nu, sigma, water_density
    real(dp) :: k
    k = fay_coefficient(law, axisymmetric)
    select case (law)
    case (law_gravity_inertial)
      if (axisymmetric) then
        r = k * (delta * g * amount * t**2)**0.25_dp
      else
        r = k * (delta * g * amount * t**2)**(1.0_dp / 3.0_dp)
      end if
    case (law_gravity_viscous)
      if (axisymmetric) then
        r = k * (delta * g * amount**2 * t**1.5_dp / sqrt(nu))**(1.0_dp / 6.0_dp)
      else
        r = k * (delta * g * amount**2 * t**1.5_dp / sqrt(nu))**0.25_dp
      end if
    case (law_surface_tension)
      r = k * (sigma**2 * t**3 / (water_density**2 * nu))**0.25_dp
    case default
      r = 0.0_dp
    end select
  end function fay_radius

  !> Time where the axisymmetric gravity-inertial and gravity-viscous radii meet, in s:
  !> t1 = (k2/k1)^4 (V / (g delta nu))^(1/3).
  pure real(dp) function inertial_viscous_transition(volume, delta, g, nu)
    real(dp), intent(in) :: volume, delta, g, nu
    inertial_viscous_transition = (fay_coefficient(law_gravity_viscous, .true.) &
                                   / fay_coefficient(law_gravity_inertial, .true.))**4 &
                                  * (volume / (g * delta * nu))**(1.0_dp / 3.0_dp)
  end function inertial_viscous_transition

  !> Time where the axisymmetric gravity-viscous and surface tension-viscous radii meet,
  !> in s: t2 = (k2/k3)^2 (delta g V^2)^(1/3) rho_w nu^(1/3) / sigma.
  pure real(dp) function viscous_tension_transition(volume, delta, g, nu, sigma, &
                                                    water_density)
    real(dp), intent(in) :: volume, delta, g, nu, sigma, water_density
    viscous_tension_transition = (fay_coefficient(law_gravity_viscous, .true.) &
                                  / fay_coefficient(law_surface_tension, .true.))**2 &
                                 * (delta * g * volume**2)**(1.0_dp / 3.0_dp) &
                                 * water_density * nu**(1.0_dp / 3.0_dp) / sigma
  end function viscous_tension_transition

  !> Volume of the cylindrical spill whose longitudinal section is diameter x height, m3.
  pure real(dp) function cylinder_volume(diameter, height)
    real(dp), intent(in) :: diameter, height
    cylinder_volume = 0.25_dp * pi * diameter**2 * height
  end function cylinder_volume

  !> The paper's comparison (its Eq. 8): the axisymmetric gravity-inertial diameter at t
  !> of the cylinder whose section is the column, in m.
  pure real(dp) function paper_fay_diameter(t, column_width, column_height, delta, g)
    real(dp), intent(in) :: t, column_width, column_height, delta, g
    paper_fay_diameter = 2.0_dp * fay_radius(law_gravity_inertial, .true., t, &
                                             cylinder_volume(column_width, column_height), &
                                             max(delta, 0.0_dp), g, 0.0_dp, 0.0_dp, 0.0_dp)
  end function paper_fay_diameter

  !> Fay's one-dimensional gravity-inertial law as a diameter at t, 2 k1 (Delta g A t^2)^(1/3)
  !> with A = column_width column_height, the section's oil (m2 per m): the law of a 2D
  !> section's slick, in m.
  pure real(dp) function planar_fay_diameter(t, column_width, column_height, delta, g)
    real(dp), intent(in) :: t, column_width, column_height, delta, g
    planar_fay_diameter = 2.0_dp * fay_radius(law_gravity_inertial, .false., t, &
                                              column_width * column_height, &
                                              max(delta, 0.0_dp), g, 0.0_dp, 0.0_dp, 0.0_dp)
  end function planar_fay_diameter

end module slick_fay
