!> The lattice a scene with moving water is laid on, along each axis: cells of about one
!> spacing whose edges include every level the scene names (the bottom, the water's
!> surface, the oil's base and top, the column's sides, the tank's top), each interval
!> between two such breaks cut into a whole number of equal cells. So the particles fill
!> the water and the oil the case describes at any spacing (docs/model.md, "The
!> lattice"): the draft, the freeboard, the column's width and the water's depth are the
!> case's, not rounded to rows. Where levels of resolution meet (the deep water, the
!> water beside the column), each level's cells are those of the coarsest level cut in
!> two per level finer, so that every coarser edge is an edge of every finer lattice and
!> a level's band can end on any of them.
module slick_lattice
  use slick_kinds, only: dp
  implicit none
  private
  public :: cell_edges, mirrored_edges, edge_at_or_below, edge_at_or_above

  !> Breaks closer than this fraction of the spacing are one.
  real(dp), parameter :: same_break = 1.0e-9_dp

contains

  !> The cell edges (m, ascending) from the first break to the last, at level
  !> `coarsening` below the coarsest (the coarsest's spacing spacing 2^coarsening).
  !> Between two breaks b1 < b2 within [plain_low, plain_high], max(1, nint((b2 - b1) /
  !> spacing)) cells of equal width; elsewhere the coarsest's max(1, nint((b2 - b1) /
  !> (spacing 2^coarsening))) cells, each cut into 2^coarsening. `breaks` in any order;
  !> repeated ones count once. Where the breaks are whole coarsest spacings apart the
  !> cells are those of a square lattice of that spacing.
  pure function cell_edges(breaks, spacing, coarsening, plain_low, plain_high) result(edges)
    real(dp), intent(in) :: breaks(:), spacing, plain_low, plain_high
    integer, intent(in) :: coarsening
    real(dp), allocatable :: edges(:)
    real(dp) :: sorted(size(breaks)), width, tolerance
    integer :: count, i, j, cells, k, split
    tolerance = same_break * spacing
    count = 0
    do i = 1, size(breaks)
      if (any(abs(sorted(1:count) - breaks(i)) <= tolerance)) cycle
      ! Insertion into the ascending list.
      j = count
      do while (j > 0)
        if (sorted(j) < breaks(i)) exit
        sorted(j + 1) = sorted(j)
        j = j - 1
      end do
      sorted(j + 1) = breaks(i)
      count = count + 1
    end do
    split = 2**coarsening
    allocate (edges(1))
    edges(1) = sorted(1)
    do i = 1, count - 1
      if (sorted(i) >= plain_low - tolerance .and. sorted(i + 1) <= plain_high + tolerance) then
        cells = max(1, nint((sorted(i + 1) - sorted(i)) / spacing))
      else
        cells = split * max(1, nint((sorted(i + 1) - sorted(i)) / (spacing * split)))
      end if
      width = (sorted(i + 1) - sorted(i)) / cells
      edges = [edges, [(sorted(i) + k * width, k = 1, cells - 1)], sorted(i + 1)]
    end do
  end function cell_edges

  !> `edges` with `layers` cells added beyond its first edge (`low`) or its last (the
  !> high side), each the mirror image of a cell inside: the lattice of a wall that
  !> stands for the fluid beside it. Where the lattice has fewer cells than `layers`, the
  !> last cell's width repeats.
  pure function mirrored_edges(edges, layers, low) result(extended)
    real(dp), intent(in) :: edges(:)
    integer, intent(in) :: layers
    logical, intent(in) :: low
    real(dp), allocatable :: extended(:)
    real(dp) :: beyond(layers), width
    integer :: n, k
    n = size(edges)
    do k = 1, layers
      if (low) then
        width = edges(min(k + 1, n)) - edges(min(k, n - 1))
        beyond(k) = edges(1) - width
        if (k > 1) beyond(k) = beyond(k - 1) - width
      else
        width = edges(max(n - k + 1, 2)) - edges(max(n - k, 1))
        beyond(k) = edges(n) + width
        if (k > 1) beyond(k) = beyond(k - 1) + width
      end if
    end do
    if (low) then
      extended = [beyond(layers:1:-1), edges]
    else
      extended = [edges, beyond]
    end if
  end function mirrored_edges

  !> The highest of `edges` (ascending) at or below `value` within [`lowest`, `highest`]
  !> (or `lowest` if none).
  pure real(dp) function edge_at_or_below(edges, value, lowest, highest) result(edge)
    real(dp), intent(in) :: edges(:), value, lowest, highest
    integer :: k
    edge = lowest
    do k = 1, size(edges)
      if (edges(k) > highest .or. edges(k) > value + same_break * abs(value)) exit
      if (edges(k) >= lowest) edge = edges(k)
    end do
  end function edge_at_or_below

  !> The lowest of `edges` (ascending) at or above `value` within [`lowest`, `highest`]
  !> (or `highest` if none).
  pure real(dp) function edge_at_or_above(edges, value, lowest, highest) result(edge)
    real(dp), intent(in) :: edges(:), value, lowest, highest
    integer :: k
    edge = highest
    do k = size(edges), 1, -1
      if (edges(k) < lowest .or. edges(k) < value - same_break * abs(value)) exit
      if (edges(k) <= highest) edge = edges(k)
    end do
  end function edge_at_or_above

end module slick_lattice
