!> Phases: every particle belongs to one, and the phase table gives each its material
!> (rest density, Tait equation of state, viscosity), whether it moves, and how it
!> interacts with every other phase.
!>
!> Six interactions cover the scenes: two particles of one fluid (the paper's
!> equations), of two fluids (the multiphase forms, which do not mix the densities of
!> the phases), and a moving particle with a fixed one, of four kinds: a boundary (the
!> fixed particle takes the moving one's pressure: the paper's still water), a wall (it
!> takes the moving one's pressure plus the hydrostatic difference between them, so that
!> a fluid at rest stays at rest against it: the tank of moving water), a symmetry
!> plane (a wall that also takes the moving particle's velocity mirrored: the half of a
!> symmetric scene), and the axis of the circular slick (the image of a particle beyond
!> the axis, which acts as the other fluid's particle would). Each has its own pair list
!> and its own pair loops (slick_pair_loops), chosen from this table before the time
!> loop. A new phase is a new row; a new kind of interaction is a new constant, a row in
!> slick_pair_loops' INTERACTIONS and a line in interaction_of.
module slick_phases
  use slick_kinds, only: dp
  implicit none
  private
  public :: phase_table, max_phases, add_phase, interaction_of
  public :: interaction_none, interaction_same_fluid, interaction_other_fluid
  public :: interaction_boundary, interaction_wall, interaction_symmetry, interaction_axis
  public :: interaction_count
  public :: partner_receives, phase_acting_as, moving_phase_count

  !> Rows of the phase table: a scene uses up to four today (oil, water, walls, the
  !> axis's images); the rest is room for a new phase without touching the table.
  integer, parameter :: max_phases = 8
  integer, parameter :: interaction_none = 0
  integer, parameter :: interaction_same_fluid = 1
  integer, parameter :: interaction_other_fluid = 2
  integer, parameter :: interaction_boundary = 3
  integer, parameter :: interaction_wall = 4
  integer, parameter :: interaction_symmetry = 5
  integer, parameter :: interaction_axis = 6
  integer, parameter :: interaction_count = 6
  !> Whether the second particle of a pair receives its share (a fixed one does not).
  logical, parameter :: partner_receives(interaction_count) = [.true., .true., .false., &
                                                               .false., .false., .false.]

  type :: phase_table
    integer :: count = 0
    character(len=16) :: name(max_phases) = ''
    logical :: moves(max_phases) = .false.
    real(dp) :: rest_density(max_phases) = 0.0_dp   !< kg/m3, rho0 of the Tait EOS
    real(dp) :: eos_b(max_phases) = 0.0_dp          !< Pa
    real(dp) :: eos_gamma(max_phases) = 7.0_dp
    !> Whether the EOS gives pressures below the atmosphere's (tension); where not, they
    !> are zero (&sph negative_pressure = 'zero').
    logical :: tension(max_phases) = .true.
    real(dp) :: viscosity(max_phases) = 0.0_dp      !< Pa s, dynamic
    !> How a fixed phase acts on moving ones: interaction_boundary, _wall, _symmetry or
    !> _axis.
    integer :: fixed_as(max_phases) = interaction_boundary
    !> interaction(p, q): how a particle of phase p is acted on by one of phase q.
    integer :: interaction(max_phases, max_phases) = interaction_none
    !> The phase whose spreading the run measures (the oil): the diameter, fronts,
    !> thickness profile and wall watch are of its particles.
    integer :: spreading = 0
  end type phase_table

contains

  !> Append a phase and set its interactions with the phases already there. Moving
  !> phases must come before fixed ones (the particles are stored in that order); a
  !> fixed phase acts as `fixed_as` (default interaction_boundary).
  pure subroutine add_phase(table, name, moves, rest_density, eos_b, eos_gamma, viscosity, &
                            fixed_as)
    type(phase_table), intent(inout) :: table
    character(len=*), intent(in) :: name
    logical, intent(in) :: moves
    real(dp), intent(in) :: rest_density, eos_b, eos_gamma, viscosity
    integer, intent(in), optional :: fixed_as
    integer :: p, q
    table%count = table%count + 1
    p = table%count
    table%name(p) = name
    table%moves(p) = moves
    table%rest_density(p) = rest_density
    table%eos_b(p) = eos_b
    table%eos_gamma(p) = eos_gamma
    table%viscosity(p) = viscosity
    if (present(fixed_as)) table%fixed_as(p) = fixed_as
    do q = 1, p
      table%interaction(p, q) = interaction_of(table%moves(p), table%moves(q), p == q, &
                                               table%fixed_as(q))
      table%interaction(q, p) = interaction_of(table%moves(q), table%moves(p), p == q, &
                                               table%fixed_as(p))
    end do
  end subroutine add_phase

  !> How many phases of the table move (they come first).
  pure integer function moving_phase_count(table)
    type(phase_table), intent(in) :: table
    moving_phase_count = count(table%moves(1:table%count))
  end function moving_phase_count

  !> The first fixed phase that acts as `interaction`, 0 when there is none.
  pure integer function phase_acting_as(table, interaction)
    type(phase_table), intent(in) :: table
    integer, intent(in) :: interaction
    integer :: p
    phase_acting_as = 0
    do p = table%count, 1, -1
      if (.not. table%moves(p) .and. table%fixed_as(p) == interaction) phase_acting_as = p
    end do
  end function phase_acting_as

  !> How a particle of a phase that moves (or not) is acted on by one of a phase that
  !> moves (or not, and then acts as `fixed_as`); `same` when both are of one phase.
  pure integer function interaction_of(receiver_moves, partner_moves, same, fixed_as)
    logical, intent(in) :: receiver_moves, partner_moves, same
    integer, intent(in) :: fixed_as
    if (.not. receiver_moves) then
      interaction_of = interaction_none
    else if (.not. partner_moves) then
      interaction_of = fixed_as
    else if (same) then
      interaction_of = interaction_same_fluid
    else
      interaction_of = interaction_other_fluid
    end if
  end function interaction_of

end module slick_phases
