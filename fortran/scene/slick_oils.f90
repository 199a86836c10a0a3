!> Oil presets a case can name (`&fluid oil = 'brent'`): density and dynamic viscosity.
!>
!> Source: typical values from producers' data sheets as listed in the Anton Paar Wiki,
!> "Viscosity of crude oil" (kinematic viscosity at the temperature given, API gravity).
!> Density is rho = 141.5 / (API + 131.5) x 999.0 kg/m3 (specific gravity against water
!> at 60 F); dynamic viscosity is the kinematic one times that density. The classes are
!> the same page's: light above 31.1 API, medium 22.3-31.1, heavy 10-22.3.
module slick_oils
  use slick_kinds, only: dp
  implicit none
  private
  public :: oil_count, oil_name, oil_density_of, oil_viscosity_of, oil_note, find_oil

  integer, parameter :: oil_count = 6
  integer, parameter :: name_length = 24

  character(len=name_length), parameter :: oil_name(oil_count) = [character(len=name_length) :: &
    'paper_light', 'brent', 'arabian_light', 'tia_juana_light', 'escalante', 'boscan']
  !> API gravity (the paper's oil: its stated 850 kg/m3).
  real(dp), parameter :: api_gravity(oil_count) = &
    [-1.0_dp, 38.05_dp, 34.2_dp, 31.9_dp, 39.6_dp, 10.1_dp]
  !> Kinematic viscosity, m2/s (the paper's oil: its 3.32e-3 Pa s over 850 kg/m3).
  real(dp), parameter :: kinematic_viscosity(oil_count) = &
    [3.32e-3_dp / 850.0_dp, 2.86e-6_dp, 10.7e-6_dp, 8.8e-6_dp, 307.0e-6_dp, 11233.0e-6_dp]
  character(len=48), parameter :: oil_note(oil_count) = [character(len=48) :: &
    'the paper''s light oil', 'light crude, viscosity at 50 C', &
    'light crude, viscosity at 20 C', 'light crude, viscosity at 38 C', &
    'light, viscous crude, viscosity at 38 C', 'heavy crude, viscosity at 38 C']

contains

  !> Index of the preset called `name`, 0 when there is none.
  pure integer function find_oil(name)
    character(len=*), intent(in) :: name
    integer :: k
    find_oil = 0
    do k = 1, oil_count
      if (trim(oil_name(k)) == trim(adjustl(name))) find_oil = k
    end do
  end function find_oil

  !> kg/m3
  pure real(dp) function oil_density_of(k)
    integer, intent(in) :: k
    if (api_gravity(k) < 0.0_dp) then
      oil_density_of = 850.0_dp
    else
      oil_density_of = 141.5_dp / (api_gravity(k) + 131.5_dp) * 999.0_dp
    end if
  end function oil_density_of

  !> Pa s
  pure real(dp) function oil_viscosity_of(k)
    integer, intent(in) :: k
    oil_viscosity_of = kinematic_viscosity(k) * oil_density_of(k)
  end function oil_viscosity_of

end module slick_oils
