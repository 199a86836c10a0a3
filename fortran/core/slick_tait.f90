!> The Tait equation of state, P = B ((rho/rho0)**gamma - 1), of each phase (the paper's
!> WCSPH): its pressure, density and sound speed, the fluid at rest under gravity, and the
!> B that keeps a column of it within a compression.
module slick_tait
  use slick_kinds, only: dp, wp
  implicit none
  private
  public :: tait_pressure, tait_density, tait_sound_speed, tait_hydrostatic
  public :: tait_column_compression, tait_b_for_compression

contains

  !> Tait pressure B ((rho/rho0)**gamma - 1), in Pa.
  elemental real(wp) function tait_pressure(rest_density, b, gamma, density)
    real(dp), intent(in) :: rest_density, b, gamma
    real(wp), intent(in) :: density
    ! A whole gamma (the usual 7) as an integer power: a few multiplications, not pow().
    if (gamma == aint(gamma)) then
      tait_pressure = real(b, wp) * ((density / real(rest_density, wp))**nint(gamma) - 1.0_wp)
    else
      tait_pressure = real(b, wp) * ((density / real(rest_density, wp))**real(gamma, wp) &
                                     - 1.0_wp)
    end if
  end function tait_pressure

  !> Density at which the Tait pressure equals `pressure`, in kg/m3.
  elemental real(dp) function tait_density(rest_density, b, gamma, pressure)
    real(dp), intent(in) :: rest_density, b, gamma, pressure
    tait_density = rest_density * (1.0_dp + pressure / b)**(1.0_dp / gamma)
  end function tait_density

  !> Pressure (Pa) at `depth` (m) below a level at `top_pressure` in a Tait fluid at rest:
  !> dP/dd = rho(P) g, whose density grows with the pressure it carries. With
  !> u = 1 + P/B it integrates to u**(1 - 1/gamma) = u_top**(1 - 1/gamma)
  !> + (1 - 1/gamma) rho0 g d / B; rho0 g d alone leaves the column lighter than its
  !> weight, and it settles. With gamma = 1, u = u_top exp(rho0 g d / B).
  elemental real(dp) function tait_hydrostatic(rest_density, b, gamma, g, top_pressure, depth)
    real(dp), intent(in) :: rest_density, b, gamma, g, top_pressure, depth
    real(dp) :: power
    if (gamma == 1.0_dp) then
      tait_hydrostatic = (b + top_pressure) * exp(rest_density * g * depth / b) - b
      return
    end if
    power = 1.0_dp - 1.0_dp / gamma
    tait_hydrostatic = b * (((1.0_dp + top_pressure / b)**power &
                             + power * rest_density * g * depth / b)**(1.0_dp / power) - 1.0_dp)
  end function tait_hydrostatic

  !> Sound speed sqrt(dP/drho) of the Tait equation, in m/s.
  elemental real(wp) function tait_sound_speed(rest_density, b, gamma, density)
    real(dp), intent(in) :: rest_density, b, gamma
    real(wp), intent(in) :: density
    real(wp) :: ratio
    ratio = density / real(rest_density, wp)
    if (gamma == aint(gamma)) then
      tait_sound_speed = sqrt(real(gamma * b / rest_density, wp) * ratio**(nint(gamma) - 1))
    else
      tait_sound_speed = sqrt(real(gamma * b / rest_density, wp) &
                              * ratio**real(gamma - 1.0_dp, wp))
    end if
  end function tait_sound_speed

  !> The compression rho/rho0 - 1 at `depth` (m) below the free surface of a Tait fluid
  !> at rest under gravity g: tait_hydrostatic's pressure there.
  elemental real(dp) function tait_column_compression(rest_density, b, gamma, g, depth)
    real(dp), intent(in) :: rest_density, b, gamma, g, depth
    tait_column_compression = tait_density(rest_density, b, gamma, &
      tait_hydrostatic(rest_density, b, gamma, g, 0.0_dp, depth)) / rest_density - 1.0_dp
  end function tait_column_compression

  !> The B (Pa) at which a Tait fluid at rest is compressed by `compression` at `depth`
  !> (m) below its free surface, tait_column_compression's inverse: with u = 1 + P/B,
  !> (rho/rho0)^(gamma - 1) = u^(1 - 1/gamma) = 1 + (1 - 1/gamma) rho0 g d / B
  !> (gamma = 1: rho/rho0 = exp(rho0 g d / B)).
  elemental real(dp) function tait_b_for_compression(rest_density, gamma, g, depth, &
                                                     compression)
    real(dp), intent(in) :: rest_density, gamma, g, depth, compression
    if (gamma == 1.0_dp) then
      tait_b_for_compression = rest_density * g * depth / log(1.0_dp + compression)
    else
      tait_b_for_compression = (1.0_dp - 1.0_dp / gamma) * rest_density * g * depth &
                               / ((1.0_dp + compression)**(gamma - 1.0_dp) - 1.0_dp)
    end if
  end function tait_b_for_compression

end module slick_tait
