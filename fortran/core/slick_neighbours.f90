!> Neighbour pairs from a cell-linked list, kept for several steps (a Verlet list), one
!> list (a pair block) per kind of interaction.
!>
!> Particles are binned into cubic cells no smaller than the largest kernel support plus
!> a skin, so every partner of a particle lies in its own cell or one of the 3**dims
!> around it. Cells are numbered with x slowest: the cells of one x column (a band) stand
!> together. Only moving particles search. For moving partners a particle looks at the
!> later particles of its own cell, the cells above it in its own column, and the three
!> (nine in 3D) cells of the next column; that visits every pair once, and a pair touches
!> only its first particle's band and the next one. The pair loops use this to add to
!> both particles of a pair without races and in an order that no thread count changes:
!> the even bands run first, in parallel, then the odd ones. For fixed partners a
!> particle looks at all the cells around it; a fixed particle receives nothing.
!>
!> Within a cell the particles stand in index order, so phase by phase; each pair goes
!> to the block of its phases' interaction (slick_phases) without a test per pair.
!>
!> The list holds every pair closer than their support plus the skin. It stays complete
!> while no two particles have closed that margin (pairs_are_stale): the solver rebuilds
!> it only when the largest displacement since the build, counted twice, plus the growth
!> of the largest support reaches the skin, and first puts the moving particles in cell
!> order (cell_ranks). Pairs beyond the support add exactly zero.
module slick_neighbours
  use slick_kinds, only: hp, wp, i8, dims
  use slick_phases, only: phase_table, interaction_count, interaction_none, &
                          interaction_boundary
  !$ use omp_lib, only: omp_get_max_threads
  implicit none
  private
  public :: pair_block, pair_list, find_pairs, pairs_are_stale, cell_ranks, follow_ranks
  public :: search_pairs, restore_pairs

  !> The pairs (i, j) of one interaction, grouped by i, groups by band.
  type :: pair_block
    integer :: count = 0
    integer, allocatable :: i(:), j(:)
    !> Group g (pairs group_start(g) .. group_start(g+1) - 1) has one first particle.
    integer :: groups = 0
    integer, allocatable :: group_start(:)
    !> Band b holds the pairs band_pair_start(b) .. band_pair_start(b+1) - 1, and the
    !> groups band_group_start(b) .. band_group_start(b+1) - 1.
    integer, allocatable :: band_pair_start(:), band_group_start(:)
    ! Filled by the equations for the current positions.
    real(wp), allocatable :: sep(:, :)      !< m, x_i - x_j (capacity, dims)
    real(wp), allocatable :: r(:)           !< m, |x_i - x_j|
    real(wp), allocatable :: h(:)           !< m, h_ij = (h_i + h_j) / 2
    real(wp), allocatable :: w(:)           !< W(r, h_ij)
    real(wp), allocatable :: gradient(:)    !< (dW/dr)/r: grad_i W = sep * gradient
  end type pair_block

  !> The pairs one thread finds in its columns, for each interaction.
  type :: found_pairs
    integer :: count(interaction_count) = 0
    integer, allocatable :: first(:, :), second(:, :)   !< (pair, interaction)
  end type found_pairs

  type :: pair_list
    type(pair_block) :: block(interaction_count)
    integer :: cells(dims) = 0                 !< cells per dimension at the last build
    integer :: bands = 0                       !< cell columns at the last build
    integer :: builds = 0                      !< how often the list was rebuilt
    ! Where the particles were at the last build, and the support and skin it used.
    real(hp), allocatable :: pos_built(:, :)
    real(wp) :: support_built = 0.0_wp
    real(wp) :: skin = 0.0_wp
    ! Cell list work space, kept between builds so the step loop does not allocate.
    !> phase_start(q, c): the first particle of phase q in cell c, in cell order;
    !> phase_start(phases + 1, c) is the first of cell c + 1.
    integer, allocatable :: phase_start(:, :), cell_order(:), cell_of(:)
    integer, allocatable :: column_end(:, :)   !< (interaction, column): pairs so far
    integer, allocatable :: share_last(:)      !< the last column of each thread's share
    real(hp), allocatable :: pos_sorted(:, :)  !< positions in cell order
    real(wp), allocatable :: support_sorted(:)
    type(found_pairs), allocatable :: shares(:)   !< the threads' parts of the search
  end type pair_list

contains

  !> Whether particles may have closed the skin since the last build: the largest
  !> displacement, counted twice, plus the growth of the largest support reaches it.
  logical function pairs_are_stale(pos, support, skin, moving, pairs) result(stale)
    real(hp), intent(in) :: pos(:, :)
    real(wp), intent(in) :: support(:), skin
    integer, intent(in) :: moving
    type(pair_list), intent(in) :: pairs
    real(hp) :: moved
    real(wp) :: largest
    integer :: a
    stale = .true.
    if (.not. allocated(pairs%pos_built) .or. pairs%skin /= skin) return
    if (size(pairs%pos_built, 1) /= size(pos, 1)) return
    moved = 0.0_hp
    largest = 0.0_wp
    !$omp parallel do schedule(static) reduction(max:moved, largest)
    do a = 1, size(pos, 1)
      if (a <= moving) moved = max(moved, sum((pos(a, :) - pairs%pos_built(a, :))**2))
      largest = max(largest, support(a))
    end do
    !$omp end parallel do
    stale = 2.0_hp * sqrt(moved) + (largest - pairs%support_built) >= skin
  end function pairs_are_stale

  !> The order the moving particles should take before a build: rank(k) is particle k's
  !> new place, by phase, then by cell (x slowest), then by its present place. Fixed
  !> particles keep theirs. With it a band's particles are neighbours in memory, and
  !> threads working on different bands do not share cache lines. The particles stay
  !> binned in `pairs` for search_pairs, once follow_ranks has renumbered them.
  subroutine cell_ranks(pos, support, skin, phase, phases, pairs, rank)
    real(hp), intent(in) :: pos(:, :)
    real(wp), intent(in) :: support(:), skin
    integer, intent(in) :: phase(:)
    type(phase_table), intent(in) :: phases
    type(pair_list), intent(inout) :: pairs
    integer, intent(out) :: rank(:)
    integer :: p, cell, k, next
    call bin_for_search(pos, support, skin, phase, phases, pairs)
    rank = [(k, k = 1, size(pos, 1))]
    next = 0
    do p = 1, phases%count
      if (.not. phases%moves(p)) cycle
      do cell = 1, product(pairs%cells)
        do k = pairs%phase_start(p, cell), pairs%phase_start(p + 1, cell) - 1
          next = next + 1
          rank(pairs%cell_order(k)) = next
        end do
      end do
    end do
  end subroutine cell_ranks

  !> The bins of cell_ranks for the particles renumbered by `rank`: the same cells, the
  !> same order within them.
  subroutine follow_ranks(pairs, rank)
    type(pair_list), intent(inout) :: pairs
    integer, intent(in) :: rank(:)
    pairs%cell_order = rank(pairs%cell_order)
    pairs%cell_of(rank) = pairs%cell_of
  end subroutine follow_ranks

  !> The grid for the particles and the particles binned into it.
  subroutine bin_for_search(pos, support, skin, phase, phases, pairs)
    real(hp), intent(in) :: pos(:, :)
    real(wp), intent(in) :: support(:), skin
    integer, intent(in) :: phase(:)
    type(phase_table), intent(in) :: phases
    type(pair_list), intent(inout) :: pairs
    real(hp) :: cell_size, low(dims)
    integer :: cells(dims)
    call choose_grid(pos, support, skin, low, cell_size, cells)
    pairs%cells = cells
    pairs%bands = cells(1)
    call bin_particles(pos, support, low, cell_size, cells, phase, phases%count, pairs)
  end subroutine bin_for_search

  !> Cells no smaller than the largest support plus the skin, over the particles' box.
  subroutine choose_grid(pos, support, skin, low, cell_size, cells)
    real(hp), intent(in) :: pos(:, :)
    real(wp), intent(in) :: support(:), skin
    real(hp), intent(out) :: low(dims), cell_size
    integer, intent(out) :: cells(dims)
    real(hp) :: span(dims)
    integer :: d
    cell_size = real(maxval(support) + skin, hp)
    do d = 1, dims
      low(d) = minval(pos(:, d))
      span(d) = maxval(pos(:, d)) - low(d)
    end do
    ! A few particles thrown far away must not make the grid huge: cells larger than the
    ! support are still correct, only slower, so grow them until the grid is O(N).
    ! Counted in reals first, so that no span overflows an integer.
    do while (product(span / cell_size + 1.0_hp) > real(max(4 * size(pos, 1), 1024), hp))
      cell_size = 2.0_hp * cell_size
    end do
    cells = int(span / cell_size) + 1
  end subroutine choose_grid

  !> Rebuild `pairs` for the particle positions. `support(k)` is the kernel support radius
  !> of particle k (2h); a pair is kept when r < (support_i + support_j) / 2 + skin.
  !> Particles after `moving` are fixed, and pairs of two fixed particles are not listed.
  !> Positions must be finite and supports positive (the solver checks its state after
  !> every step).
  subroutine find_pairs(pos, support, skin, moving, phase, phases, pairs)
    real(hp), intent(in) :: pos(:, :)
    real(wp), intent(in) :: support(:), skin
    integer, intent(in) :: moving, phase(:)
    type(phase_table), intent(in) :: phases
    type(pair_list), intent(inout) :: pairs
    call bin_for_search(pos, support, skin, phase, phases, pairs)
    call search_pairs(pos, support, skin, moving, phases, pairs)
  end subroutine find_pairs

  !> find_pairs for particles already binned (bin_for_search, or cell_ranks and
  !> follow_ranks).
  subroutine search_pairs(pos, support, skin, moving, phases, pairs)
    real(hp), intent(in) :: pos(:, :)
    real(wp), intent(in) :: support(:), skin
    integer, intent(in) :: moving
    type(phase_table), intent(in) :: phases
    type(pair_list), intent(inout) :: pairs
    integer :: n, kind, share

    n = size(pos, 1)
    pairs%builds = pairs%builds + 1
    pairs%skin = skin
    if (allocated(pairs%pos_built)) then
      if (size(pairs%pos_built, 1) /= n) deallocate (pairs%pos_built)
    end if
    if (.not. allocated(pairs%pos_built)) allocate (pairs%pos_built(n, dims))
    pairs%pos_built = pos
    pairs%support_built = maxval(support)
    do kind = 1, interaction_count
      pairs%block(kind)%count = 0
      if (.not. allocated(pairs%block(kind)%i)) call grow(pairs%block(kind), max(16, 8 * n))
    end do
    call search_columns(pairs%cells, moving, skin, phases, pairs)

    ! Joined in thread order, the threads' lists are those one thread finds in one pass
    ! over the columns, whatever the number of threads.
    do kind = 1, interaction_count
      associate (b => pairs%block(kind))
        if (sum(pairs%shares%count(kind)) > size(b%i)) call grow(b, sum(pairs%shares%count(kind)))
        do share = 1, size(pairs%shares)
          associate (found => pairs%shares(share))
            b%i(b%count + 1:b%count + found%count(kind)) = found%first(1:found%count(kind), kind)
            b%j(b%count + 1:b%count + found%count(kind)) = found%second(1:found%count(kind), kind)
            b%count = b%count + found%count(kind)
          end associate
        end do
        call band_starts(pairs, kind, b)
        call find_groups(b)
      end associate
    end do
  end subroutine search_pairs

  !> Threads search runs of columns with about equal numbers of moving particles, one run
  !> each, into pairs%shares; column_end(kind, c) counts the pairs of kind `kind` found
  !> up to column c within its thread's share.
  subroutine search_columns(cells, moving, skin, phases, pairs)
    integer, intent(in) :: cells(dims), moving
    real(wp), intent(in) :: skin
    type(phase_table), intent(in) :: phases
    type(pair_list), intent(inout) :: pairs
    integer :: shares, share
    shares = 1
    !$ shares = max(1, min(omp_get_max_threads(), cells(1)))
    if (allocated(pairs%shares)) then
      if (size(pairs%shares) /= shares) deallocate (pairs%shares)
    end if
    if (.not. allocated(pairs%shares)) allocate (pairs%shares(shares))
    if (allocated(pairs%column_end)) then
      if (size(pairs%column_end, 2) < cells(1)) deallocate (pairs%column_end)
    end if
    if (.not. allocated(pairs%column_end)) allocate (pairs%column_end(interaction_count, cells(1)))
    if (allocated(pairs%share_last)) deallocate (pairs%share_last)
    allocate (pairs%share_last(0:shares))
    associate (column_last => pairs%share_last)
      call split_columns(pairs%phase_start, phases, cells, column_last)
      !$omp parallel do schedule(static, 1)
      do share = 1, shares
        call search(column_last(share - 1) + 1, column_last(share), cells, moving, skin, &
                    phases, pairs%phase_start, pairs%cell_order, pairs%pos_sorted, &
                    pairs%support_sorted, pairs%shares(share), pairs%column_end)
      end do
      !$omp end parallel do
    end associate
  end subroutine search_columns

  !> column_last(s): the last cell column of share s (column_last(0) = 0), cut so that
  !> each share holds about the same number of moving particles.
  pure subroutine split_columns(phase_start, phases, cells, column_last)
    integer, intent(in) :: phase_start(:, :), cells(dims)
    type(phase_table), intent(in) :: phases
    integer, intent(out) :: column_last(0:)
    integer :: shares, share, column, per_column
    integer(i8) :: total, seen
    shares = ubound(column_last, 1)
    per_column = product(cells(2:))
    total = moving_in(1, product(cells))
    column_last = cells(1)
    column_last(0) = 0
    share = 1
    seen = 0
    do column = 1, cells(1)
      seen = seen + moving_in((column - 1) * per_column + 1, column * per_column)
      do while (share < shares .and. seen * shares >= total * share)
        column_last(share) = column
        share = share + 1
      end do
    end do
    ! A share may be empty (more shares than columns with particles); columns stay in order.
    do share = 1, shares
      column_last(share) = max(column_last(share), column_last(share - 1))
    end do

  contains

    !> Moving particles of cells first..last.
    pure integer(i8) function moving_in(first, last)
      integer, intent(in) :: first, last
      integer :: q
      moving_in = 0
      do q = 1, phases%count
        if (phases%moves(q)) moving_in = moving_in + sum(int(phase_start(q + 1, first:last) &
                                                             - phase_start(q, first:last), i8))
      end do
    end function moving_in

  end subroutine split_columns

  !> The pairs of the moving particles in cell columns first_column..last_column.
  subroutine search(first_column, last_column, cells, moving, skin, phases, phase_start, &
                    cell_order, pos_sorted, support_sorted, found, column_end)
    integer, intent(in) :: first_column, last_column, cells(dims), moving
    real(wp), intent(in) :: skin
    type(phase_table), intent(in) :: phases
    integer, intent(in) :: phase_start(:, :), cell_order(:)
    real(hp), intent(in) :: pos_sorted(:, :)
    real(wp), intent(in) :: support_sorted(:)
    type(found_pairs), intent(inout) :: found
    integer, intent(inout) :: column_end(:, :)
    integer :: column, cell, first_cell, last_cell, p, q, pa, other, s
    integer :: offsets(dims, 3**dims), half, whole, at(dims), around(dims)

    call stencils(offsets, half, whole)
    found%count = 0
    if (.not. allocated(found%first)) &
      allocate (found%first(1024, interaction_count), found%second(1024, interaction_count))
    do column = first_column, last_column
      first_cell = (column - 1) * product(cells(2:)) + 1
      last_cell = column * product(cells(2:))
      do cell = first_cell, last_cell
        at = coordinates(cell, cells)
        do p = 1, phases%count
          if (.not. phases%moves(p)) cycle
          do pa = phase_start(p, cell), phase_start(p + 1, cell) - 1
            ! Moving partners: later in a's own cell, then the half stencil.
            do q = p, phases%count
              if (.not. phases%moves(q)) cycle
              call add_partners(pa, max(pa + 1, phase_start(q, cell)), &
                                phase_start(q + 1, cell) - 1, phases%interaction(p, q))
            end do
            do s = 1, half
              around = at + offsets(:, s)
              if (any(around < 0 .or. around >= cells)) cycle
              other = cell_number(around, cells)
              do q = 1, phases%count
                if (phases%moves(q)) call add_partners(pa, phase_start(q, other), &
                                                       phase_start(q + 1, other) - 1, &
                                                       phases%interaction(p, q))
              end do
            end do
            ! Fixed partners in all the cells around, since fixed particles do not search.
            if (moving == size(cell_order)) cycle
            do s = 1, whole
              around = at + offsets(:, s)
              if (any(around < 0 .or. around >= cells)) cycle
              other = cell_number(around, cells)
              do q = 1, phases%count
                if (.not. phases%moves(q)) call add_partners(pa, phase_start(q, other), &
                                                             phase_start(q + 1, other) - 1, &
                                                             phases%interaction(p, q))
              end do
            end do
          end do
        end do
      end do
      column_end(:, column) = found%count
    end do

  contains

    !> Particle cell_order(pa)'s partners among the candidates first..last (in cell
    !> order), appended to the pairs of interaction `kind`.
    subroutine add_partners(pa, first, last, kind)
      integer, intent(in) :: pa, first, last, kind
      integer :: more
      more = last - first + 1
      if (more <= 0 .or. kind == interaction_none) return
      if (found%count(kind) + more > size(found%first, 1)) call widen_found(found, more)
      call append_partners(cell_order(pa), pos_sorted(pa, :), support_sorted(pa), &
                           cell_order(first:last), pos_sorted(first:last, :), &
                           support_sorted(first:last), skin, found%first(:, kind), &
                           found%second(:, kind), found%count(kind))
    end subroutine add_partners

  end subroutine search

  !> Offsets of the cells a particle searches: the first `half` give each pair of moving
  !> particles once (the cells after its own in its column, then the whole next
  !> column), all `whole` = 3**dims the cells around (for fixed partners).
  pure subroutine stencils(offsets, half, whole)
    integer, intent(out) :: offsets(dims, 3**dims), half, whole
    integer :: k, d, code, offset(dims), later(3**dims), count
    whole = 3**dims
    count = 0
    ! Each offset in -1..1 per dimension; "later" when the first non-zero offset, from x
    ! on, is +1: the next column (x = +1), or the same column and a later cell in it.
    do k = 0, whole - 1
      code = k
      do d = dims, 1, -1
        offset(d) = mod(code, 3) - 1
        code = code / 3
      end do
      offsets(:, k + 1) = offset
      later(k + 1) = 0
      do d = 1, dims
        if (offset(d) /= 0) then
          if (offset(d) == 1) later(k + 1) = 1
          exit
        end if
      end do
    end do
    half = 0
    block
      integer :: sorted(dims, 3**dims)
      sorted = offsets
      do k = 1, whole
        if (later(k) == 1) then
          half = half + 1
          offsets(:, half) = sorted(:, k)
        end if
      end do
      count = half
      do k = 1, whole
        if (later(k) == 0) then
          count = count + 1
          offsets(:, count) = sorted(:, k)
        end if
      end do
    end block
  end subroutine stencils

  !> 0-based cell coordinates of cell number `cell` (x slowest).
  pure function coordinates(cell, cells) result(at)
    integer, intent(in) :: cell, cells(dims)
    integer :: at(dims), code, d
    code = cell - 1
    do d = dims, 1, -1
      at(d) = mod(code, cells(d))
      code = code / cells(d)
    end do
  end function coordinates

  pure integer function cell_number(at, cells)
    integer, intent(in) :: at(dims), cells(dims)
    integer :: d
    cell_number = at(1)
    do d = 2, dims
      cell_number = cell_number * cells(d) + at(d)
    end do
    cell_number = cell_number + 1
  end function cell_number

  !> Counting sort of the particles by cell: cell c holds cell_order(phase_start(1, c) :
  !> phase_start(phases + 1, c) - 1) in increasing index, so phase by phase.
  subroutine bin_particles(pos, support, low, cell_size, cells, phase, phases, pairs)
    real(hp), intent(in) :: pos(:, :), low(dims), cell_size
    real(wp), intent(in) :: support(:)
    integer, intent(in) :: cells(dims), phase(:), phases
    type(pair_list), intent(inout) :: pairs
    integer :: n, k, cell, count, q, d, at(dims), in_cell

    n = size(pos, 1)
    count = product(cells)
    if (allocated(pairs%phase_start)) then
      if (size(pairs%phase_start, 1) /= phases + 1 .or. size(pairs%phase_start, 2) < count + 1) &
        deallocate (pairs%phase_start)
    end if
    if (.not. allocated(pairs%phase_start)) allocate (pairs%phase_start(phases + 1, count + 1))
    if (allocated(pairs%cell_of)) then
      if (size(pairs%cell_of) /= n) deallocate (pairs%cell_of, pairs%cell_order, &
                                                pairs%pos_sorted, pairs%support_sorted)
    end if
    if (.not. allocated(pairs%cell_of)) allocate (pairs%cell_of(n), pairs%cell_order(n), &
                                                  pairs%pos_sorted(n, dims), &
                                                  pairs%support_sorted(n))

    ! Counts per (phase, cell), then their running sum in cell-major order.
    pairs%phase_start(:, 1:count + 1) = 0
    do k = 1, n
      do d = 1, dims
        at(d) = min(int((pos(k, d) - low(d)) / cell_size), cells(d) - 1)
      end do
      cell = cell_number(at, cells)
      pairs%cell_of(k) = cell
      pairs%phase_start(phase(k), cell) = pairs%phase_start(phase(k), cell) + 1
    end do
    k = 1
    do cell = 1, count
      do q = 1, phases
        in_cell = pairs%phase_start(q, cell)
        pairs%phase_start(q, cell) = k
        k = k + in_cell
      end do
      pairs%phase_start(phases + 1, cell) = k
    end do
    pairs%phase_start(:, count + 1) = n + 1
    ! Place in increasing index: each (phase, cell) fills from its start.
    block
      integer :: fill(phases, count)
      fill = pairs%phase_start(1:phases, 1:count)
      do k = 1, n
        cell = pairs%cell_of(k)
        pairs%cell_order(fill(phase(k), cell)) = k
        fill(phase(k), cell) = fill(phase(k), cell) + 1
      end do
    end block
    pairs%pos_sorted = pos(pairs%cell_order, :)
    pairs%support_sorted = support(pairs%cell_order)
  end subroutine bin_particles

  !> Append (a, b) to (first, second) for each candidate b of `order` (positions and
  !> supports in cand_pos, cand_support) closer to a than their mean support plus the
  !> skin; `count` pairs are kept, and the arrays must have room for every candidate.
  !> Without branches: each candidate is written and the count moves on only for
  !> partners (about a third of the candidates are, so a branch would be mispredicted
  !> often).
  pure subroutine append_partners(a, pos_a, support_a, order, cand_pos, cand_support, skin, &
                                  first, second, count)
    integer, intent(in) :: a, order(:)
    real(hp), intent(in) :: pos_a(dims), cand_pos(:, :)
    real(wp), intent(in) :: support_a, cand_support(:), skin
    integer, intent(inout) :: first(:), second(:), count
    integer :: k, d
    real(hp) :: r2, reach
    do k = 1, size(order)
      r2 = 0.0_hp
      do d = 1, dims
        r2 = r2 + (pos_a(d) - cand_pos(k, d))**2
      end do
      reach = 0.5_hp * real(support_a + cand_support(k), hp) + real(skin, hp)
      first(count + 1) = a
      second(count + 1) = order(k)
      count = count + merge(1, 0, r2 < reach * reach)
    end do
  end subroutine append_partners

  !> band_pair_start of `b`, the block of interaction `kind`, from the pairs each share
  !> found up to each of its columns.
  subroutine band_starts(pairs, kind, b)
    type(pair_list), intent(in) :: pairs
    integer, intent(in) :: kind
    type(pair_block), intent(inout) :: b
    integer :: column, base, share
    if (allocated(b%band_pair_start)) then
      if (size(b%band_pair_start) /= pairs%bands + 1) deallocate (b%band_pair_start)
    end if
    if (.not. allocated(b%band_pair_start)) allocate (b%band_pair_start(pairs%bands + 1))
    base = 0
    b%band_pair_start(1) = 1
    do share = 1, size(pairs%shares)
      do column = pairs%share_last(share - 1) + 1, pairs%share_last(share)
        b%band_pair_start(column + 1) = base + pairs%column_end(kind, column) + 1
      end do
      base = base + pairs%shares(share)%count(kind)
    end do
  end subroutine band_starts

  !> Set the lists as a checkpoint stored them, with the positions and support of their
  !> build: the next steps then use exactly the list an uninterrupted run would have used.
  subroutine restore_pairs(kind, i, j, band_pair_start, pairs)
    integer, intent(in) :: kind, i(:), j(:), band_pair_start(:)
    type(pair_list), intent(inout) :: pairs
    associate (b => pairs%block(kind))
      call grow(b, max(16, size(i)))
      b%count = size(i)
      b%i(1:size(i)) = i
      b%j(1:size(j)) = j
      if (allocated(b%band_pair_start)) deallocate (b%band_pair_start)
      b%band_pair_start = band_pair_start
      pairs%bands = size(band_pair_start) - 1
      call find_groups(b)
    end associate
  end subroutine restore_pairs

  !> Groups (runs of one first particle) and the first group of each band. A particle's
  !> pairs all lie in its own band, so bands begin and end with groups.
  subroutine find_groups(b)
    type(pair_block), intent(inout) :: b
    integer :: k, band, bands
    bands = size(b%band_pair_start) - 1
    if (allocated(b%group_start)) then
      if (size(b%group_start) < b%count + 1) deallocate (b%group_start)
    end if
    if (.not. allocated(b%group_start)) allocate (b%group_start(size(b%i) + 1))
    if (allocated(b%band_group_start)) then
      if (size(b%band_group_start) /= bands + 1) deallocate (b%band_group_start)
    end if
    if (.not. allocated(b%band_group_start)) allocate (b%band_group_start(bands + 1))
    b%groups = 0
    do k = 1, b%count
      if (k > 1) then
        if (b%i(k) == b%i(k - 1)) cycle
      end if
      b%groups = b%groups + 1
      b%group_start(b%groups) = k
    end do
    b%group_start(b%groups + 1) = b%count + 1
    k = 1
    do band = 1, bands + 1
      do while (k <= b%groups)
        if (b%group_start(k) >= b%band_pair_start(band)) exit
        k = k + 1
      end do
      b%band_group_start(band) = k
    end do
  end subroutine find_groups

  !> Room for `more` pairs more in every list of `found`.
  pure subroutine widen_found(found, more)
    type(found_pairs), intent(inout) :: found
    integer, intent(in) :: more
    integer, allocatable :: wider(:, :)
    integer :: capacity
    capacity = 2 * size(found%first, 1) + more
    allocate (wider(capacity, interaction_count))
    wider(1:size(found%first, 1), :) = found%first
    call move_alloc(wider, found%first)
    allocate (wider(capacity, interaction_count))
    wider(1:size(found%second, 1), :) = found%second
    call move_alloc(wider, found%second)
  end subroutine widen_found

  !> Room for `capacity` pairs in `b`, its pairs kept.
  pure subroutine grow(b, capacity)
    type(pair_block), intent(inout) :: b
    integer, intent(in) :: capacity
    integer, allocatable :: wider(:)
    integer :: kept
    kept = min(b%count, capacity)
    allocate (wider(capacity))
    if (allocated(b%i)) wider(1:kept) = b%i(1:kept)
    call move_alloc(wider, b%i)
    allocate (wider(capacity))
    if (allocated(b%j)) wider(1:kept) = b%j(1:kept)
    call move_alloc(wider, b%j)
    if (allocated(b%sep)) deallocate (b%sep, b%r, b%h, b%w, b%gradient)
    allocate (b%sep(capacity, dims), b%r(capacity), b%h(capacity), b%w(capacity), &
              b%gradient(capacity))
  end subroutine grow

end module slick_neighbours
