!> The oil's thickness profile and the slick's extent measured from it.
!>
!> The paper's diameter is set by the one oil particle furthest out, which does not
!> converge with the particle size. The thickness profile h(x) is the oil volume per unit
!> length along x: in 2D, the areas m/rho of the oil particles whose centres fall in each
!> bin, summed and divided by the bin's width. The extent is the width over which h
!> exceeds a threshold, measured like the paper's diameter: twice the larger distance of
!> the outer edges of the first and last bins over it from the spreading centre.
module slick_profile
  use slick_kinds, only: dp, hp, wp
  implicit none
  private
  public :: thickness_profile, slick_extent, interpolated_extent

contains

  !> thickness(k), in m, of the bins [low + (k-1) width, low + k width) from the oil
  !> particles at x with areas `volume` (m2 per m of section); particles outside the bins
  !> count in the first or last.
  pure subroutine thickness_profile(x, volume, low, width, thickness)
    real(hp), intent(in) :: x(:)
    real(wp), intent(in) :: volume(:)
    real(dp), intent(in) :: low, width
    real(dp), intent(out) :: thickness(:)
    integer :: a, bin
    thickness = 0.0_dp
    do a = 1, size(x)
      bin = min(max(int((real(x(a), dp) - low) / width) + 1, 1), size(thickness))
      thickness(bin) = thickness(bin) + real(volume(a), dp)
    end do
    thickness = thickness / width
  end subroutine thickness_profile

  !> The extent (m) of the slick whose profile is `thickness` (bins from `low`, of
  !> `width`): twice the larger distance from `centre` of the outer edges of the first and
  !> last bins thicker than `threshold`; 0 when none is.
  pure real(dp) function slick_extent(thickness, low, width, threshold, centre) result(extent)
    real(dp), intent(in) :: thickness(:), low, width, threshold, centre
    integer :: first, last
    extent = 0.0_dp
    first = findloc(thickness > threshold, .true., dim=1)
    if (first == 0) return
    last = findloc(thickness > threshold, .true., dim=1, back=.true.)
    extent = 2.0_dp * max(centre - (low + (first - 1) * width), low + last * width - centre)
  end function slick_extent

  !> The extent (m) where the profile, linear between the bins' centres (and falling to
  !> zero half a bin beyond its ends), crosses `threshold`: twice the larger distance
  !> from `centre` of the outermost crossings; 0 when no bin is thicker. It moves with
  !> the oil rather than a bin at a time.
  pure real(dp) function interpolated_extent(thickness, low, width, threshold, centre) &
      result(extent)
    real(dp), intent(in) :: thickness(:), low, width, threshold, centre
    integer :: first, last
    real(dp) :: left, right
    extent = 0.0_dp
    first = findloc(thickness > threshold, .true., dim=1)
    if (first == 0) return
    last = findloc(thickness > threshold, .true., dim=1, back=.true.)
    left = low + (first - 0.5_dp) * width - width * crossing(thickness(first), outside(first - 1))
    right = low + (last - 0.5_dp) * width + width * crossing(thickness(last), outside(last + 1))
    extent = 2.0_dp * max(centre - left, right - centre)

  contains

    !> The thickness of bin k, zero beyond the profile.
    pure real(dp) function outside(k)
      integer, intent(in) :: k
      outside = 0.0_dp
      if (k >= 1 .and. k <= size(thickness)) outside = thickness(k)
    end function outside

    !> Where between a bin's centre (0) and the next one's (1) the thickness falls from
    !> `inner` (> threshold) to `outer` (<= threshold) through the threshold.
    pure real(dp) function crossing(inner, outer)
      real(dp), intent(in) :: inner, outer
      crossing = (inner - threshold) / (inner - outer)
    end function crossing

  end function interpolated_extent

end module slick_profile
