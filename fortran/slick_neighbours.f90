!> Neighbour pairs from a cell-linked list, kept for several steps (a Verlet list).
!>
!> Particles are binned into square cells no smaller than the largest kernel support plus
!> a skin, so every partner of a particle lies in its own cell or one of the eight around
!> it. Only moving particles search: for moving partners a cell is paired with itself and
!> with four of its neighbours (east, north-west, north, north-east), which visits every
!> pair exactly once, and for fixed partners with all nine cells around (fixed particles
!> never search, so each such pair is still found once). The pair sums of the equations
!> are then accumulated on both particles at once. Cost and memory are O(N).
!>
!> The list holds every pair closer than their support plus the skin. It stays complete
!> while no two particles have closed that margin: refresh_pairs rebuilds it only when
!> the largest displacement since the build, counted twice, plus the growth of the
!> largest support exceeds the skin. Pairs beyond the support cost a little work and add
!> exactly zero (W = 0 there).
module slick_neighbours
  use slick_kinds, only: dp, i8
  !$ use omp_lib, only: omp_get_max_threads
  implicit none
  private
  public :: pair_list, restore_pairs, find_pairs, refresh_pairs

  !> The pairs one thread finds in its band of cell rows: (first, second) of two moving
  !> particles, and (fixed_first, fixed_second) with a fixed partner.
  type :: band_pairs
    integer :: count = 0, fixed = 0
    integer, allocatable :: first(:), second(:), fixed_first(:), fixed_second(:)
  end type band_pairs

  !> Pairs (i, j), each listed once, at most one of them fixed (then j); the pairs of two
  !> moving particles come first (1..moving), grouped by i, those with a fixed partner
  !> after them.
  type :: pair_list
    integer :: count = 0
    integer :: moving = 0
    integer :: builds = 0                    !< how often the list was rebuilt
    integer, allocatable :: i(:), j(:)
    !> Runs of pairs with the same i: group g is pairs group_start(g) to
    !> group_start(g+1) - 1. Threads take whole groups, so each sums its particle's share
    !> in registers.
    integer :: groups = 0
    integer, allocatable :: group_start(:)
    real(dp), allocatable :: dx(:), dy(:)    !< m, x_i - x_j, filled by the equations
    real(dp), allocatable :: r(:)            !< m, |x_i - x_j|, filled by the equations
    real(dp), allocatable :: w(:)            !< W(r, h_ij), filled by the equations
    real(dp), allocatable :: gradient(:)     !< (dW/dr)/r: grad_i W = (dx, dy) * gradient
    real(dp), allocatable :: h(:)            !< m, h_ij = (h_i + h_j)/2, filled by the equations
    ! Where the particles were at the last build, and the support and skin it used.
    real(dp), allocatable :: x_built(:), y_built(:)
    real(dp) :: support_built = 0.0_dp
    real(dp) :: skin = 0.0_dp
    ! Cell list work space, kept between builds so the step loop does not allocate.
    integer, allocatable :: cell_start(:), cell_order(:), cell_of(:), moving_end(:)
    ! Positions and supports in cell order, so the search reads its candidates in sequence.
    real(dp), allocatable :: x_sorted(:), y_sorted(:), support_sorted(:)
    type(band_pairs), allocatable :: bands(:)   !< the threads' shares of the search
  end type pair_list

  ! Offsets of the four neighbour cells that, with the cell itself, cover each pair once.
  integer, parameter :: half_stencil(2, 4) = reshape([1, 0, -1, 1, 0, 1, 1, 1], [2, 4])

contains

  !> Bring the list up to date for the current positions: rebuild it when particles may
  !> have closed the skin. The separations of the pairs are the equations' to compute.
  subroutine refresh_pairs(x, y, support, skin, mobile, pairs)
    real(dp), intent(in) :: x(:), y(:), support(:)
    real(dp), intent(in) :: skin
    integer, intent(in) :: mobile
    type(pair_list), intent(inout) :: pairs
    real(dp) :: moved

    if (allocated(pairs%x_built) .and. pairs%skin == skin) then
      if (size(pairs%x_built) == size(x)) then
        moved = sqrt(maxval((x(1:mobile) - pairs%x_built(1:mobile))**2 &
                            + (y(1:mobile) - pairs%y_built(1:mobile))**2))
        if (2.0_dp * moved + (maxval(support) - pairs%support_built) < skin) return
      end if
    end if
    call find_pairs(x, y, support, skin, mobile, pairs)
  end subroutine refresh_pairs

  !> Rebuild `pairs` for the particle positions. `support(k)` is the kernel support radius
  !> of particle k (2h); a pair is kept when r < (support_i + support_j) / 2 + skin.
  !> Particles after `mobile` are fixed: pairs of two fixed particles are not listed.
  !> Positions must be finite and supports positive (the solver checks its state after
  !> every step).
  subroutine find_pairs(x, y, support, skin, mobile, pairs)
    real(dp), intent(in) :: x(:), y(:), support(:)
    real(dp), intent(in) :: skin
    integer, intent(in) :: mobile
    type(pair_list), intent(inout) :: pairs
    real(dp) :: cell_size, x_min, y_min, span_x, span_y
    integer :: n, nx, ny, band, bands, moving, fixed

    n = size(x)
    pairs%count = 0
    pairs%moving = 0
    pairs%builds = pairs%builds + 1
    pairs%skin = skin
    if (.not. allocated(pairs%i)) call grow(pairs, max(16, 8 * n))
    if (allocated(pairs%x_built)) then
      if (size(pairs%x_built) /= n) deallocate (pairs%x_built, pairs%y_built)
    end if
    if (.not. allocated(pairs%x_built)) allocate (pairs%x_built(n), pairs%y_built(n))
    pairs%x_built = x
    pairs%y_built = y
    pairs%support_built = maxval(support)
    if (n < 2) return

    cell_size = maxval(support) + skin
    x_min = minval(x)
    y_min = minval(y)
    ! A few particles thrown far away must not make the grid huge: cells larger than the
    ! support are still correct, only slower, so grow them until the grid is O(N).
    ! Counted in reals first, so that no span overflows an integer.
    span_x = maxval(x) - x_min
    span_y = maxval(y) - y_min
    do while ((span_x / cell_size + 1.0_dp) * (span_y / cell_size + 1.0_dp) &
              > real(max(4 * n, 1024), dp))
      cell_size = 2.0_dp * cell_size
    end do
    nx = int(span_x / cell_size) + 1
    ny = int(span_y / cell_size) + 1
    call bin_particles(x, y, x_min, y_min, cell_size, nx, ny, mobile, pairs)
    call sort_by_cell(x, y, support, pairs)

    ! Joined in band order, the bands' lists are those one thread finds in one pass over
    ! the rows, whatever the number of threads.
    call search_bands(nx, ny, mobile, skin, pairs)
    bands = size(pairs%bands)
    moving = sum(pairs%bands%count)
    fixed = sum(pairs%bands%fixed)
    if (moving + fixed > size(pairs%i)) call grow(pairs, moving + fixed)
    do band = 1, bands
      call join(pairs%bands(band)%first, pairs%bands(band)%second, pairs%bands(band)%count)
    end do
    pairs%moving = pairs%count
    do band = 1, bands
      call join(pairs%bands(band)%fixed_first, pairs%bands(band)%fixed_second, &
                pairs%bands(band)%fixed)
    end do
    call find_groups(pairs)

  contains

    !> Append the first `kept` pairs (first, second) of a band to the list.
    subroutine join(first, second, kept)
      integer, intent(in) :: first(:), second(:), kept
      pairs%i(pairs%count + 1:pairs%count + kept) = first(1:kept)
      pairs%j(pairs%count + 1:pairs%count + kept) = second(1:kept)
      pairs%count = pairs%count + kept
    end subroutine join

  end subroutine find_pairs

  !> Threads search bands of cell rows with about equal numbers of moving particles, one
  !> band each, into pairs%bands.
  subroutine search_bands(nx, ny, mobile, skin, pairs)
    integer, intent(in) :: nx, ny, mobile
    real(dp), intent(in) :: skin
    type(pair_list), intent(inout) :: pairs
    integer :: bands
    bands = 1
    !$ bands = max(1, min(omp_get_max_threads(), ny))
    if (allocated(pairs%bands)) then
      if (size(pairs%bands) /= bands) deallocate (pairs%bands)
    end if
    if (.not. allocated(pairs%bands)) allocate (pairs%bands(bands))
    block
      integer :: row_end(0:bands), band
      call split_rows(pairs%cell_start, pairs%moving_end, nx, ny, row_end)
      !$omp parallel do schedule(static, 1)
      do band = 1, bands
        call search_rows(row_end(band - 1) + 1, row_end(band), nx, ny, mobile, skin, &
                         pairs%cell_start, pairs%moving_end, pairs%cell_order, &
                         pairs%x_sorted, pairs%y_sorted, pairs%support_sorted, &
                         pairs%bands(band))
      end do
      !$omp end parallel do
    end block
  end subroutine search_bands

  !> row_end(b): the last cell row of band b (row_end(0) = 0), cut so that each band holds
  !> about the same number of moving particles.
  pure subroutine split_rows(cell_start, moving_end, nx, ny, row_end)
    integer, intent(in) :: cell_start(:), moving_end(:), nx, ny
    integer, intent(out) :: row_end(0:)
    integer :: bands, band, cy, total, seen
    bands = ubound(row_end, 1)
    total = sum(moving_end(1:nx * ny) - cell_start(1:nx * ny) + 1)
    row_end = ny
    row_end(0) = 0
    band = 1
    seen = 0
    do cy = 1, ny
      seen = seen + moving_in_row(cy)
      ! In 8-byte integers: particles times threads may pass 2**31.
      do while (band < bands .and. int(seen, i8) * bands >= int(total, i8) * band)
        row_end(band) = cy
        band = band + 1
      end do
    end do
    ! A band may be empty (more bands than rows with particles); rows stay in order.
    do band = 1, bands
      row_end(band) = max(row_end(band), row_end(band - 1))
    end do

  contains

    pure integer function moving_in_row(cy)
      integer, intent(in) :: cy
      integer :: first_cell
      first_cell = 1 + (cy - 1) * nx
      moving_in_row = sum(moving_end(first_cell:first_cell + nx - 1) &
                          - cell_start(first_cell:first_cell + nx - 1) + 1)
    end function moving_in_row

  end subroutine split_rows

  !> The pairs of the moving particles in cell rows first_row..last_row, into `found`.
  !> Only moving particles search: a fixed one has no pairs of its own kind, and with
  !> still water most particles are fixed. In each cell the moving particles come first
  !> (they have the lower indices), up to moving_end.
  subroutine search_rows(first_row, last_row, nx, ny, mobile, skin, cell_start, moving_end, &
                         cell_order, xs, ys, ss, found)
    integer, intent(in) :: first_row, last_row, nx, ny, mobile
    real(dp), intent(in) :: skin
    integer, intent(in) :: cell_start(:), moving_end(:), cell_order(:)
    real(dp), intent(in) :: xs(:), ys(:), ss(:)
    type(band_pairs), intent(inout) :: found
    integer :: cell, cx, cy, s, pa, other, ox, oy

    found%count = 0
    found%fixed = 0
    if (.not. allocated(found%first)) &
      allocate (found%first(1024), found%second(1024), found%fixed_first(1024), &
                found%fixed_second(1024))
    do cy = first_row, last_row
      do cx = 1, nx
        cell = cx + (cy - 1) * nx
        do pa = cell_start(cell), moving_end(cell)
          ! Moving partners: later in a's own cell's order (s = 0), then in the four cells
          ! of the half stencil, so that each pair is found once.
          do s = 0, 4
            if (s == 0) then
              call add_partners(pa, pa + 1, moving_end(cell), to_fixed=.false.)
            else
              ox = cx + half_stencil(1, s)
              oy = cy + half_stencil(2, s)
              if (ox < 1 .or. ox > nx .or. oy > ny) cycle
              other = ox + (oy - 1) * nx
              call add_partners(pa, cell_start(other), moving_end(other), to_fixed=.false.)
            end if
          end do
          ! Fixed partners in all nine cells around, since fixed particles do not search.
          if (mobile == size(cell_order)) cycle
          do oy = max(cy - 1, 1), min(cy + 1, ny)
            do ox = max(cx - 1, 1), min(cx + 1, nx)
              other = ox + (oy - 1) * nx
              call add_partners(pa, moving_end(other) + 1, cell_start(other + 1) - 1, &
                                to_fixed=.true.)
            end do
          end do
        end do
      end do
    end do

  contains

    !> Particle cell_order(pa)'s partners among the candidates first..last (in cell
    !> order), appended to the moving list or to the list with a fixed partner.
    subroutine add_partners(pa, first, last, to_fixed)
      integer, intent(in) :: pa, first, last
      logical, intent(in) :: to_fixed
      integer :: more
      more = last - first + 1
      if (more <= 0) return
      if (to_fixed) then
        if (found%fixed + more > size(found%fixed_first)) &
          call widen(found%fixed_first, found%fixed_second, found%fixed, &
                     2 * size(found%fixed_first) + more)
        call append_partners(cell_order(pa), xs(pa), ys(pa), ss(pa), cell_order(first:last), &
                             xs(first:last), ys(first:last), ss(first:last), skin, &
                             found%fixed_first, found%fixed_second, found%fixed)
      else
        if (found%count + more > size(found%first)) &
          call widen(found%first, found%second, found%count, 2 * size(found%first) + more)
        call append_partners(cell_order(pa), xs(pa), ys(pa), ss(pa), cell_order(first:last), &
                             xs(first:last), ys(first:last), ss(first:last), skin, &
                             found%first, found%second, found%count)
      end if
    end subroutine add_partners

  end subroutine search_rows

  !> (first, second) reallocated to `capacity`, their first `kept` pairs kept.
  pure subroutine widen(first, second, kept, capacity)
    integer, allocatable, intent(inout) :: first(:), second(:)
    integer, intent(in) :: kept, capacity
    integer, allocatable :: wider(:)
    allocate (wider(capacity))
    if (kept > 0) wider(1:kept) = first(1:kept)
    call move_alloc(wider, first)
    allocate (wider(capacity))
    if (kept > 0) wider(1:kept) = second(1:kept)
    call move_alloc(wider, second)
  end subroutine widen

  !> Set the list to pairs (i, j), the first `moving` of two moving particles, as a
  !> checkpoint stored them with the positions and support of their build: the next
  !> steps then use exactly the list an uninterrupted run would have used.
  subroutine restore_pairs(i, j, moving, x_built, y_built, support_built, skin, builds, pairs)
    integer, intent(in) :: i(:), j(:), moving, builds
    real(dp), intent(in) :: x_built(:), y_built(:), support_built, skin
    type(pair_list), intent(inout) :: pairs
    call grow(pairs, max(16, size(i)))
    pairs%count = size(i)
    pairs%moving = moving
    pairs%i(1:size(i)) = i
    pairs%j(1:size(j)) = j
    pairs%x_built = x_built
    pairs%y_built = y_built
    pairs%support_built = support_built
    pairs%skin = skin
    pairs%builds = builds
    call find_groups(pairs)
  end subroutine restore_pairs

  subroutine find_groups(pairs)
    type(pair_list), intent(inout) :: pairs
    integer :: k
    if (allocated(pairs%group_start)) then
      if (size(pairs%group_start) < pairs%count + 1) deallocate (pairs%group_start)
    end if
    if (.not. allocated(pairs%group_start)) allocate (pairs%group_start(size(pairs%i) + 1))
    pairs%groups = 0
    do k = 1, pairs%count
      if (k > 1) then
        ! A new group where i changes, and where the pairs with a fixed partner begin.
        if (pairs%i(k) == pairs%i(k - 1) .and. k /= pairs%moving + 1) cycle
      end if
      pairs%groups = pairs%groups + 1
      pairs%group_start(pairs%groups) = k
    end do
    pairs%group_start(pairs%groups + 1) = pairs%count + 1
  end subroutine find_groups

  !> Counting sort of the particles by cell: cell c holds
  !> cell_order(cell_start(c) : cell_start(c+1) - 1), in increasing index, so its moving
  !> particles (1..mobile) first, up to moving_end(c).
  subroutine bin_particles(x, y, x_min, y_min, cell_size, nx, ny, mobile, pairs)
    real(dp), intent(in) :: x(:), y(:), x_min, y_min, cell_size
    integer, intent(in) :: nx, ny, mobile
    type(pair_list), intent(inout) :: pairs
    integer :: n, k, cell, cells

    n = size(x)
    cells = nx * ny
    if (allocated(pairs%cell_start)) then
      if (size(pairs%cell_start) < cells + 1) deallocate (pairs%cell_start)
    end if
    if (.not. allocated(pairs%cell_start)) allocate (pairs%cell_start(cells + 1))
    if (allocated(pairs%moving_end)) then
      if (size(pairs%moving_end) < cells) deallocate (pairs%moving_end)
    end if
    if (.not. allocated(pairs%moving_end)) allocate (pairs%moving_end(cells))
    if (allocated(pairs%cell_of)) then
      if (size(pairs%cell_of) /= n) deallocate (pairs%cell_of, pairs%cell_order)
    end if
    if (.not. allocated(pairs%cell_of)) allocate (pairs%cell_of(n), pairs%cell_order(n))

    pairs%cell_start(1:cells + 1) = 0
    pairs%moving_end(1:cells) = 0
    do k = 1, n
      cell = min(int((x(k) - x_min) / cell_size), nx - 1) + 1 &
             + min(int((y(k) - y_min) / cell_size), ny - 1) * nx
      pairs%cell_of(k) = cell
      pairs%cell_start(cell + 1) = pairs%cell_start(cell + 1) + 1
      if (k <= mobile) pairs%moving_end(cell) = pairs%moving_end(cell) + 1
    end do
    pairs%cell_start(1) = 1
    do cell = 1, cells
      pairs%cell_start(cell + 1) = pairs%cell_start(cell + 1) + pairs%cell_start(cell)
    end do
    ! Fill from the back so that each cell lists its particles in increasing index.
    do k = n, 1, -1
      cell = pairs%cell_of(k)
      pairs%cell_start(cell + 1) = pairs%cell_start(cell + 1) - 1
      pairs%cell_order(pairs%cell_start(cell + 1)) = k
    end do
    ! cell_start(c+1) now points at the first particle of c; shift back by one cell.
    pairs%cell_start(1:cells) = pairs%cell_start(2:cells + 1)
    pairs%cell_start(cells + 1) = n + 1
    ! moving_end held the count of moving particles of each cell.
    pairs%moving_end(1:cells) = pairs%cell_start(1:cells) + pairs%moving_end(1:cells) - 1
  end subroutine bin_particles

  !> Append (a, b) to (first, second) for each candidate b of `order` (positions and
  !> supports in xs, ys, ss) closer to a than their mean support plus the skin; `count`
  !> pairs are kept, and the arrays must have room for every candidate. Particle a goes
  !> first in its pairs, so each particle's pairs stand together and the equations can
  !> sum them in registers. Without branches: each candidate is written and the count
  !> moves on only for partners (about a third of the candidates are, so a branch would
  !> be mispredicted often).
  pure subroutine append_partners(a, xa, ya, support_a, order, xs, ys, ss, skin, first, &
                                  second, count)
    integer, intent(in) :: a, order(:)
    real(dp), intent(in) :: xa, ya, support_a, xs(:), ys(:), ss(:), skin
    integer, intent(inout) :: first(:), second(:), count
    integer :: k
    real(dp) :: dx, dy, reach
    do k = 1, size(order)
      dx = xa - xs(k)
      dy = ya - ys(k)
      reach = 0.5_dp * (support_a + ss(k)) + skin
      first(count + 1) = a
      second(count + 1) = order(k)
      count = count + merge(1, 0, dx * dx + dy * dy < reach * reach)
    end do
  end subroutine append_partners

  !> Positions and supports in cell order: x_sorted(p) = x(cell_order(p)).
  subroutine sort_by_cell(x, y, support, pairs)
    real(dp), intent(in) :: x(:), y(:), support(:)
    type(pair_list), intent(inout) :: pairs
    if (allocated(pairs%x_sorted)) then
      if (size(pairs%x_sorted) /= size(x)) &
        deallocate (pairs%x_sorted, pairs%y_sorted, pairs%support_sorted)
    end if
    if (.not. allocated(pairs%x_sorted)) &
      allocate (pairs%x_sorted(size(x)), pairs%y_sorted(size(x)), pairs%support_sorted(size(x)))
    pairs%x_sorted = x(pairs%cell_order)
    pairs%y_sorted = y(pairs%cell_order)
    pairs%support_sorted = support(pairs%cell_order)
  end subroutine sort_by_cell

  subroutine grow(pairs, capacity)
    type(pair_list), intent(inout) :: pairs
    integer, intent(in) :: capacity

    call widen(pairs%i, pairs%j, min(pairs%count, capacity), capacity)
    if (allocated(pairs%dx)) deallocate (pairs%dx, pairs%dy, pairs%r, pairs%w, &
                                         pairs%gradient, pairs%h)
    allocate (pairs%dx(capacity), pairs%dy(capacity), pairs%r(capacity), pairs%w(capacity), &
              pairs%gradient(capacity), pairs%h(capacity))
  end subroutine grow

end module slick_neighbours
