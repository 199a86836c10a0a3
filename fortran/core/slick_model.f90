!> The constants of the SPH discretisation a run uses, resolved from the case once before
!> the time loop; the materials are in the phase table (slick_phases).
module slick_model
  use slick_kinds, only: dp, wp, dims
  use slick_hydrostatic_split, only: rest_column
  use slick_geometry, only: geometry_planar
  use slick_level_coupling, only: couple_nowhere
  implicit none
  private
  public :: sph_model

  type :: sph_model
    integer :: kernel = 1                     !< slick_kernels' identifier
    real(wp) :: av_alpha = 0.3_wp             !< Eq. 6
    real(wp) :: av_beta = 0.0_wp              !< Eq. 6
    real(wp) :: av_epsilon = 0.01_wp          !< Eq. 6 denominator |x|^2 + epsilon h^2
    real(wp) :: moment_floor = 0.25_wp        !< smallest CSPM moment divided by
    real(wp) :: density_diffusion = 0.0_wp    !< delta of the density diffusion, 0 = none
    real(wp) :: interface_diffusion = 0.0_wp  !< delta of the pressure diffusion across fluids
    !> The particle shifting's A: a moving particle drifts at -A U h grad C, U the largest
    !> speed of the moving particles (0 = no shifting; docs/model.md).
    real(wp) :: shifting = 0.0_wp
    !> The position divergence div r = -sum_b V_b |x_ab|^2 (dW/dr)/r of a particle
    !> inside the fluid on the lattice (dims times the lattice's moment): where a
    !> particle's is less, a free surface is near and its shift is cut.
    real(wp) :: full_spread = 2.0_wp
    real(dp) :: gravity = 9.81_dp             !< m/s2, acting in -y
    !> m/s2, the pressure gradient per unit density of the fluid at rest under the model's
    !> pressure sum: gravity over the lattice's kernel moment (slick_scene::rest_gravity)
    real(dp) :: rest_gravity = 9.81_dp
    !> The hydrostatic split (&sph hydrostatic_split): the water's rest state, tabulated in
    !> depth; its depth 0 = none.
    type(rest_column) :: split
    !> Levels of resolution of the water (slick_refinement).
    integer :: levels = 1
    !> Which particles' pressure sums lose their response to the mean pressure around them
    !> (slick_level_coupling's scopes): none, those with a partner of another level (more
    !> than one level), or every one (&sph pressure_reference = 'local_mean').
    integer :: coupling_scope = couple_nowhere
    !> Whether the coupling leaves out particles at a free surface (the layer criterion's
    !> split layer is the free surface, and a particle there is held by its surface's own
    !> response; slick_level_coupling).
    logical :: uncoupled_surface = .false.
    logical :: cspm_gradient = .true.         !< divide the pressure term by the moments
    logical :: laminar_viscosity = .true.     !< the viscous term of Eq. 2
    logical :: variable_smoothing = .true.    !< Eq. 5
    !> Unit normal of the symmetry plane, into the fluid (a scene run by halves).
    real(wp) :: symmetry_normal(dims) = 0.0_wp
    !> slick_geometry's constant: a planar section, or the meridian plane (r, z) of an
    !> axisymmetric flow, r = x - axis_x (the circular slick; docs/model.md).
    integer :: geometry = geometry_planar
    real(wp) :: axis_x = 0.0_wp               !< m, x of the axis (axisymmetric)
    real(wp) :: axis_park = 0.0_wp            !< m, where unused axis images wait (slick_axis)
  end type sph_model

end module slick_model
