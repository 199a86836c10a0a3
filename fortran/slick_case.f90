!> The case: every input of a run, read from a namelist file, checked, and written back
!> as the effective case with every default filled in.
!>
!> Groups: &scene (geometry), &fluid (oil, water, gravity), &sph (discretisation),
!> &time, &boundary (planes and collisions), &output. Any variable may be left out.
module slick_case
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use slick_kinds, only: dp, pi, message_length, path_length
  use slick_status, only: status_ok, status_bad_syntax, status_bad_value, status_output_failed
  use slick_namelist, only: namelist_group, read_text_file, parse_groups, names_in_listing, &
                            lower, snippet
  use slick_kernels, only: kernel_id
  use slick_oils, only: find_oil, oil_name, oil_density_of, oil_viscosity_of
  implicit none
  private
  public :: case_config, max_planes, read_case, write_case, unset
  public :: reduced_gravity_fraction, effective_gravity, fay_diameter, collapse_time

  integer, parameter :: max_planes = 16
  !> Sentinel of variables whose default depends on others (end_time, particle_radius, ...):
  !> a value no case means, so that end_time = -1 is refused rather than taken as unset.
  real(dp), parameter :: unset = -huge(1.0_dp)
  integer, parameter :: name_length = 32

  type, public :: scene_config
    real(dp) :: tank_length = 20.0_dp        !< m, the tank spans 0 <= x <= tank_length
    real(dp) :: tank_height = 1.5_dp         !< m, above the tank bottom y = 0
    real(dp) :: plane_level = 0.5_dp         !< m, the rigid plane at water level
    real(dp) :: column_width = 1.0_dp        !< m
    real(dp) :: column_height = 1.0_dp       !< m, h0 of Eq. 10
    real(dp) :: column_centre = 10.0_dp      !< m, x of the column's axis
    real(dp) :: spread_centre = unset        !< m, x from which the radius is measured
    real(dp) :: particle_spacing = 0.02_dp   !< m, dx
    character(len=name_length) :: water = 'none'  !< 'none' or 'static'
  end type scene_config

  type, public :: fluid_config
    character(len=name_length) :: oil = 'paper_light'  !< a preset of slick_oils
    real(dp) :: oil_density = unset          !< kg/m3, rho0 of the Tait EOS; default: the oil's
    real(dp) :: oil_viscosity = unset        !< Pa s, dynamic; default: the oil's
    real(dp) :: water_density = 1000.0_dp    !< kg/m3
    real(dp) :: water_viscosity = 1.0e-3_dp  !< Pa s, dynamic
    real(dp) :: gravity = 9.81_dp            !< m/s2
    character(len=name_length) :: gravity_model = 'full'  !< 'full' or 'reduced'
  end type fluid_config

  type, public :: sph_config
    character(len=name_length) :: kernel = 'cubic_spline'  !< or 'wendland_c2'
    real(dp) :: smoothing_ratio = 1.3_dp     !< initial h / dx
    real(dp) :: eos_b = 0.85e5_dp            !< Pa, B of the Tait EOS
    real(dp) :: eos_gamma = 7.0_dp
    real(dp) :: av_alpha = 0.30_dp           !< Eq. 6
    real(dp) :: av_beta = 0.0_dp             !< Eq. 6
    real(dp) :: av_epsilon = 0.01_dp         !< Eq. 6 denominator |x_ab|^2 + av_epsilon h_ab^2
    integer :: renormalise_every = 1         !< CSPM density (Eq. 4) every N steps, 0 = never
    character(len=name_length) :: pressure_gradient = 'cspm'  !< or 'symmetric' (Eq. 2)
    real(dp) :: cspm_moment_floor = 0.25_dp  !< smallest kernel-gradient moment divided by
    logical :: variable_smoothing = .true.   !< Eq. 5
    logical :: laminar_viscosity = .true.    !< the viscous term of Eq. 2
    character(len=name_length) :: initial_pressure = 'hydrostatic'  !< or 'zero'
    !> Margin of the neighbour list as a fraction of the initial support 2 h0: the list
    !> is rebuilt only when particles may have moved that far toward each other.
    real(dp) :: neighbour_skin = 0.1_dp
  end type sph_config

  type, public :: time_config
    real(dp) :: time_step = 1.41e-4_dp       !< s, fixed; 0 chooses it from the CFL limit
    real(dp) :: end_time = unset             !< s, default t_f of Eq. 10
    character(len=name_length) :: integrator = 'euler'  !< or 'symplectic_euler', 'leapfrog'
    real(dp) :: cfl_number = 0.25_dp         !< warn when dt exceeds this fraction of h/c
  end type time_config

  type, public :: boundary_config
    real(dp) :: restitution = 0.92_dp        !< CR of Eqs. 7-8
    real(dp) :: particle_radius = unset      !< m, r of Eq. 8, default dx/2
    !> -1: the tank's side walls and the plane at water level; otherwise the planes below.
    integer :: plane_count = -1
    real(dp) :: plane_x(max_planes) = 0.0_dp         !< m, a point on each plane
    real(dp) :: plane_y(max_planes) = 0.0_dp
    real(dp) :: plane_normal_x(max_planes) = 0.0_dp  !< normal pointing into the fluid
    real(dp) :: plane_normal_y(max_planes) = 0.0_dp
  end type boundary_config

  type, public :: output_config
    character(len=path_length) :: run_name = ''       !< default: the case file's stem
    character(len=path_length) :: output_root = 'runs'
    integer :: series_every = 1              !< steps between rows of series.csv
    integer :: snapshot_every = 0            !< steps between VTK snapshots, 0 = none
    logical :: progress = .true.             !< print progress lines while running
    integer :: checkpoint_every = 0          !< steps between checkpoints, 0 = none
  end type output_config

  !> Limits of the run-time health checks (slick_health); a run that breaks one stops.
  type, public :: checks_config
    real(dp) :: density_tolerance = 0.5_dp   !< largest |rho/rho0 - 1|
    real(dp) :: courant_limit = 1.0_dp       !< largest dt (c + |v|) / h during the run
    real(dp) :: min_neighbours = 4.0_dp      !< fewest neighbours per particle, on average
    real(dp) :: max_neighbours = 200.0_dp    !< most neighbours per particle, on average
    real(dp) :: min_spacing_ratio = 1.0e-6_dp !< closest approach of two particles / dx
    integer :: check_every = 10              !< steps between the pair and plane checks
  end type checks_config

  type :: case_config
    character(len=path_length) :: path = ''  !< the file read, as named to the user
    type(scene_config) :: scene
    type(fluid_config) :: fluid
    type(sph_config) :: sph
    type(time_config) :: time
    type(boundary_config) :: boundary
    type(output_config) :: output
    type(checks_config) :: checks
  end type case_config

  ! The namelist groups are read into and written from these module variables; the names
  ! are what a case file says, so they mirror the components of the types above.
  real(dp) :: tank_length, tank_height, plane_level, column_width, column_height
  real(dp) :: column_centre, spread_centre, particle_spacing
  character(len=name_length) :: water
  real(dp) :: oil_density, oil_viscosity, water_density, water_viscosity, gravity
  character(len=name_length) :: gravity_model, oil
  character(len=name_length) :: kernel, pressure_gradient, initial_pressure
  real(dp) :: smoothing_ratio, eos_b, eos_gamma, av_alpha, av_beta, av_epsilon
  real(dp) :: cspm_moment_floor, neighbour_skin
  integer :: renormalise_every
  logical :: variable_smoothing, laminar_viscosity
  real(dp) :: time_step, end_time, cfl_number
  character(len=name_length) :: integrator
  real(dp) :: restitution, particle_radius
  integer :: plane_count
  real(dp) :: plane_x(max_planes), plane_y(max_planes)
  real(dp) :: plane_normal_x(max_planes), plane_normal_y(max_planes)
  character(len=path_length) :: run_name, output_root
  integer :: series_every, snapshot_every, checkpoint_every
  logical :: progress
  real(dp) :: density_tolerance, courant_limit, min_neighbours, max_neighbours
  real(dp) :: min_spacing_ratio
  integer :: check_every

  namelist /scene/ tank_length, tank_height, plane_level, column_width, column_height, &
    column_centre, spread_centre, particle_spacing, water
  namelist /fluid/ oil, oil_density, oil_viscosity, water_density, water_viscosity, gravity, &
    gravity_model
  namelist /sph/ kernel, smoothing_ratio, eos_b, eos_gamma, av_alpha, av_beta, av_epsilon, &
    renormalise_every, pressure_gradient, cspm_moment_floor, variable_smoothing, &
    laminar_viscosity, initial_pressure, neighbour_skin
  namelist /time/ time_step, end_time, integrator, cfl_number
  namelist /boundary/ restitution, particle_radius, plane_count, plane_x, plane_y, &
    plane_normal_x, plane_normal_y
  namelist /output/ run_name, output_root, series_every, snapshot_every, progress, &
    checkpoint_every
  namelist /checks/ density_tolerance, courant_limit, min_neighbours, max_neighbours, &
    min_spacing_ratio, check_every

  character(len=*), parameter :: group_names = '&scene, &fluid, &sph, &time, &boundary, &output, &checks'

contains

  !> Read, complete and check a case file. `label` names the file in messages (it may
  !> differ from `path` when Python hands over a copy with overrides applied).
  subroutine read_case(path, label, case, status, message)
    character(len=*), intent(in) :: path, label
    type(case_config), intent(out) :: case
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=:), allocatable :: text
    type(namelist_group), allocatable :: groups(:)
    integer :: g, k

    case%path = label
    call read_text_file(path, text, status, message)
    if (status /= status_ok) then
      ! read_text_file names the path it opened; the user knows the file by its label.
      if (path /= label) message = trim(label)//message(len_trim(path) + 1:)
      return
    end if
    call parse_groups(label, text, groups, status, message)
    if (status /= status_ok) return

    call to_namelist(case)
    do g = 1, size(groups)
      do k = 1, size(groups(g)%items)
        call read_item(label, groups(g)%name, groups(g)%items(k)%name, &
                       groups(g)%items(k)%text, status, message)
        if (status /= status_ok) return
      end do
    end do
    call from_namelist(case)

    call complete_defaults(case)
    call check_case(case, status, message)
  end subroutine read_case

  !> Write the effective case, every group with every variable, to `path`.
  subroutine write_case(case, path, status, message)
    type(case_config), intent(in) :: case
    character(len=*), intent(in) :: path
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios
    character(len=message_length) :: io_message

    status = status_ok
    message = ''
    call to_namelist(case)
    open (newunit=unit, file=path, status='replace', action='write', delim='apostrophe', &
          iostat=ios, iomsg=io_message)
    if (ios == 0) then
      write (unit, '(a)', iostat=ios, iomsg=io_message) &
        '! Effective case of '//trim(case%path)//': every variable, defaults filled in.'
      if (ios == 0) write (unit, nml=scene, iostat=ios, iomsg=io_message)
      if (ios == 0) write (unit, nml=fluid, iostat=ios, iomsg=io_message)
      if (ios == 0) write (unit, nml=sph, iostat=ios, iomsg=io_message)
      if (ios == 0) write (unit, nml=time, iostat=ios, iomsg=io_message)
      if (ios == 0) write (unit, nml=boundary, iostat=ios, iomsg=io_message)
      if (ios == 0) write (unit, nml=output, iostat=ios, iomsg=io_message)
      if (ios == 0) write (unit, nml=checks, iostat=ios, iomsg=io_message)
      close (unit)
    end if
    if (ios /= 0) then
      status = status_output_failed
      message = trim(path)//': cannot write the effective case: '//trim(io_message)
    end if
  end subroutine write_case

  !> Read one `name = value` item of a group into the namelist variables, and when the
  !> compiler refuses it, say whether the name or the value is wrong.
  subroutine read_item(label, group, name, text, status, message)
    character(len=*), intent(in) :: label, group, name, text
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=:), allocatable :: record
    character(len=message_length) :: io_message
    character(len=2000) :: listing(64)
    character(len=64), allocatable :: known(:)
    integer :: ios, k, eq, listing_status
    character(len=:), allocatable :: kind_hint, value
    character(len=16) :: index_text

    status = status_ok
    message = ''
    record = '&'//group//' '//text//' /'
    listing = ''
    select case (group)
    case ('scene')
      read (record, nml=scene, iostat=ios, iomsg=io_message)
      write (listing, nml=scene, delim='apostrophe', iostat=listing_status)
    case ('fluid')
      read (record, nml=fluid, iostat=ios, iomsg=io_message)
      write (listing, nml=fluid, delim='apostrophe', iostat=listing_status)
    case ('sph')
      read (record, nml=sph, iostat=ios, iomsg=io_message)
      write (listing, nml=sph, delim='apostrophe', iostat=listing_status)
    case ('time')
      read (record, nml=time, iostat=ios, iomsg=io_message)
      write (listing, nml=time, delim='apostrophe', iostat=listing_status)
    case ('boundary')
      read (record, nml=boundary, iostat=ios, iomsg=io_message)
      write (listing, nml=boundary, delim='apostrophe', iostat=listing_status)
    case ('output')
      read (record, nml=output, iostat=ios, iomsg=io_message)
      write (listing, nml=output, delim='apostrophe', iostat=listing_status)
    case ('checks')
      read (record, nml=checks, iostat=ios, iomsg=io_message)
      write (listing, nml=checks, delim='apostrophe', iostat=listing_status)
    case default
      status = status_bad_syntax
      message = trim(label)//': unknown group &'//group//' (known groups: '//group_names//')'
      return
    end select
    if (ios == 0) return

    status = status_bad_syntax
    call names_in_listing(listing, known)
    do k = 1, size(known)
      if (trim(known(k)) == name) exit
    end do
    if (k > size(known)) then
      message = trim(label)//': &'//group//': unknown variable "'//snippet(name, 1)// &
                '" (known: '//joined(known)//')'
      return
    end if
    ! The listing shows the current value of the variable, which tells its type.
    kind_hint = 'a value of the right type'
    do k = 1, size(listing)
      eq = index(listing(k), '=')
      if (eq == 0) cycle
      if (lower(trim(adjustl(listing(k)(1:eq - 1)))) /= name) cycle
      value = adjustl(listing(k)(eq + 1:))
      if (value(1:1) == "'") then
        kind_hint = "a quoted string, for example "//name//" = 'text'"
      else if (value(1:1) == 'T' .or. value(1:1) == 'F') then
        kind_hint = 'a logical, .true. or .false.'
      else if (scan(value, '.Ee') > 0) then
        kind_hint = 'a real number'
      else
        kind_hint = 'an integer'
      end if
      exit
    end do
    eq = index(text, '=')
    ! Only the planes' variables are arrays; a subscript outside them fails the same way.
    if (index(text(1:eq), '(') > 0) then
      write (index_text, '(i0)') max_planes
      kind_hint = kind_hint//' at an index 1 to '//trim(index_text)
    end if
    message = trim(label)//': &'//group//': bad value for "'//name//'": '// &
              snippet(adjustl(text(eq + 1:)), 1)//' (expected '//kind_hint//')'
  end subroutine read_item

  !> Fill the variables whose defaults follow from others.
  subroutine complete_defaults(case)
    type(case_config), intent(inout) :: case
    integer :: preset
    preset = find_oil(case%fluid%oil)
    if (preset > 0) then
      ! Variables the file states win over the preset's.
      if (case%fluid%oil_density == unset) case%fluid%oil_density = oil_density_of(preset)
      if (case%fluid%oil_viscosity == unset) case%fluid%oil_viscosity = oil_viscosity_of(preset)
    end if
    associate (s => case%scene, b => case%boundary, t => case%time, o => case%output)
      if (s%spread_centre == unset) s%spread_centre = 0.5_dp * s%tank_length
      if (b%particle_radius == unset) b%particle_radius = 0.5_dp * s%particle_spacing
      if (t%end_time == unset .and. reduced_gravity_fraction(case) > 0.0_dp &
          .and. case%fluid%gravity > 0.0_dp) t%end_time = collapse_time(case)
      if (b%plane_count == -1) then
        b%plane_count = 3
        b%plane_x(1:3) = [0.0_dp, s%tank_length, 0.0_dp]
        b%plane_y(1:3) = [0.0_dp, 0.0_dp, s%plane_level]
        b%plane_normal_x(1:3) = [1.0_dp, -1.0_dp, 0.0_dp]
        b%plane_normal_y(1:3) = [0.0_dp, 0.0_dp, 1.0_dp]
      end if
      if (len_trim(o%run_name) == 0) o%run_name = file_stem(case%path)
    end associate
  end subroutine complete_defaults

  !> Ranges and choices; the first violation found is reported.
  subroutine check_case(case, status, message)
    type(case_config), intent(in) :: case
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: k
    real(dp) :: norm, particles
    character(len=16) :: index_text
    real(dp), parameter :: max_particles = 5.0e7_dp

    status = status_ok
    message = ''
    associate (s => case%scene, f => case%fluid, p => case%sph, t => case%time, &
               b => case%boundary, o => case%output)
      call positive('scene', 'tank_length', s%tank_length)
      call positive('scene', 'tank_height', s%tank_height)
      call positive('scene', 'particle_spacing', s%particle_spacing)
      call positive('scene', 'column_width', s%column_width)
      call positive('scene', 'column_height', s%column_height)
      call within('scene', 'plane_level', s%plane_level, 0.0_dp, s%tank_height, &
                  '0 <= plane_level <= tank_height')
      call within('scene', 'column_centre', s%column_centre, 0.5_dp * s%column_width, &
                  s%tank_length - 0.5_dp * s%column_width, &
                  'the column (column_centre +- column_width/2) inside 0 <= x <= tank_length')
      call within('scene', 'column_height', s%column_height, 0.0_dp, &
                  s%tank_height - s%plane_level, &
                  'plane_level + column_height <= tank_height (the column inside the tank)')
      call within('scene', 'particle_spacing', s%particle_spacing, 0.0_dp, &
                  min(s%column_width, s%column_height), &
                  'particle_spacing <= column_width and column_height')
      call one_of('scene', 'water', s%water, [character(len=name_length) :: 'none', 'static'])
      ! About 1.2 kB a particle: past this the allocation would fail, or outgrow the machine.
      if (status == status_ok) then
        particles = (s%column_width / s%particle_spacing) * (s%column_height / s%particle_spacing)
        if (s%water == 'static') particles = particles + (s%tank_length / s%particle_spacing) &
                                              * (s%plane_level / s%particle_spacing)
        if (particles > max_particles) then
          write (index_text, '(es10.3)') particles
          call fail('scene', 'particle_spacing', 'it makes '//trim(adjustl(index_text))// &
                    ' particles; at most 5e7 are allowed')
        end if
      end if

      if (status == status_ok .and. find_oil(f%oil) == 0) call one_of('fluid', 'oil', f%oil, &
          oil_name)
      call positive('fluid', 'oil_density', f%oil_density)
      call positive('fluid', 'water_density', f%water_density)
      call non_negative('fluid', 'oil_viscosity', f%oil_viscosity)
      call non_negative('fluid', 'water_viscosity', f%water_viscosity)
      call non_negative('fluid', 'gravity', f%gravity)
      call one_of('fluid', 'gravity_model', f%gravity_model, &
                  [character(len=name_length) :: 'full', 'reduced'])
      if (status == status_ok .and. f%gravity_model == 'reduced' .and. &
          f%oil_density >= f%water_density) call fail('fluid', 'oil_density', &
          'gravity_model = ''reduced'' needs oil_density < water_density (a floating oil)')

      if (status == status_ok .and. kernel_id(p%kernel) == 0) call one_of('sph', 'kernel', &
          p%kernel, [character(len=name_length) :: 'cubic_spline', 'wendland_c2'])
      call within('sph', 'smoothing_ratio', p%smoothing_ratio, 0.5_dp, 3.0_dp, &
                  '0.5 <= smoothing_ratio <= 3')
      call positive('sph', 'eos_b', p%eos_b)
      call within('sph', 'eos_gamma', p%eos_gamma, 1.0_dp, 10.0_dp, '1 <= eos_gamma <= 10')
      call non_negative('sph', 'av_alpha', p%av_alpha)
      call non_negative('sph', 'av_beta', p%av_beta)
      call positive('sph', 'av_epsilon', p%av_epsilon)
      if (status == status_ok .and. p%renormalise_every < 0) call fail('sph', &
          'renormalise_every', 'allowed: 0 (never) or a whole number of steps >= 1')
      call one_of('sph', 'pressure_gradient', p%pressure_gradient, &
                  [character(len=name_length) :: 'cspm', 'symmetric'])
      call within('sph', 'cspm_moment_floor', p%cspm_moment_floor, 1.0e-3_dp, 1.0_dp, &
                  '0.001 <= cspm_moment_floor <= 1')
      call one_of('sph', 'initial_pressure', p%initial_pressure, &
                  [character(len=name_length) :: 'hydrostatic', 'zero'])
      call within('sph', 'neighbour_skin', p%neighbour_skin, 0.0_dp, 1.0_dp, &
                  '0 <= neighbour_skin <= 1 (a fraction of the support 2h)')

      if (status == status_ok .and. .not. (t%time_step >= 0.0_dp .and. &
          ieee_is_finite(t%time_step))) call fail('time', 'time_step', &
          'allowed: a finite time step > 0 s, or 0 to choose it from the CFL limit, got '// &
          real_text(t%time_step))
      if (status == status_ok .and. t%end_time == unset) call fail('time', 'end_time', &
          'no default: Eq. 10 needs gravity > 0 and oil_density < water_density; give end_time')
      call positive('time', 'end_time', t%end_time)
      call one_of('time', 'integrator', t%integrator, &
                  [character(len=name_length) :: 'euler', 'symplectic_euler', 'leapfrog'])
      call positive('time', 'cfl_number', t%cfl_number)
      if (status == status_ok .and. t%end_time > 1.0e9_dp * t%time_step .and. &
          t%time_step > 0.0_dp) call fail('time', &
          'time_step', 'end_time / time_step must stay below 1e9 steps')

      call within('boundary', 'restitution', b%restitution, 0.0_dp, 1.0_dp, &
                  '0 <= restitution <= 1')
      call positive('boundary', 'particle_radius', b%particle_radius)
      if (status == status_ok .and. (b%plane_count < 0 .or. b%plane_count > max_planes)) then
        write (index_text, '(i0)') max_planes
        call fail('boundary', 'plane_count', 'allowed: -1 (the tank''s planes) or 0 to '// &
                  trim(index_text))
      end if
      do k = 1, b%plane_count
        if (status /= status_ok) exit
        norm = hypot(b%plane_normal_x(k), b%plane_normal_y(k))
        write (index_text, '(i0)') k
        if (norm < 1.0e-12_dp) call fail('boundary', 'plane_normal_x('//trim(index_text)// &
            ')', 'the normal of plane '//trim(index_text)//' is zero')
      end do

      if (status == status_ok .and. o%series_every < 1) call fail('output', 'series_every', &
          'allowed: a whole number of steps >= 1')
      if (status == status_ok .and. o%snapshot_every < 0) call fail('output', &
          'snapshot_every', 'allowed: 0 (none) or a whole number of steps >= 1')
      if (status == status_ok .and. (len_trim(o%run_name) == 0 .or. &
          index(o%run_name, '/') > 0)) call fail('output', 'run_name', &
          'allowed: a non-empty name without "/"')
      if (status == status_ok .and. o%checkpoint_every < 0) call fail('output', &
          'checkpoint_every', 'allowed: 0 (none) or a whole number of steps >= 1')

      associate (c => case%checks)
        call positive('checks', 'density_tolerance', c%density_tolerance)
        call positive('checks', 'courant_limit', c%courant_limit)
        call non_negative('checks', 'min_neighbours', c%min_neighbours)
        if (status == status_ok .and. .not. c%max_neighbours > c%min_neighbours) call fail( &
            'checks', 'max_neighbours', 'allowed: a number above min_neighbours')
        call within('checks', 'min_spacing_ratio', c%min_spacing_ratio, 0.0_dp, 1.0_dp, &
                    '0 <= min_spacing_ratio <= 1')
        if (status == status_ok .and. c%check_every < 0) call fail('checks', 'check_every', &
            'allowed: 0 (only the per-step checks) or a whole number of steps >= 1')
      end associate
    end associate

  contains

    subroutine fail(group, name, allowed)
      character(len=*), intent(in) :: group, name, allowed
      status = status_bad_value
      message = trim(case%path)//': &'//group//': '//name//' is out of range; '//allowed
    end subroutine fail

    subroutine positive(group, name, value)
      character(len=*), intent(in) :: group, name
      real(dp), intent(in) :: value
      if (status /= status_ok) return
      if (.not. (value > 0.0_dp .and. ieee_is_finite(value))) call fail(group, name, &
          'allowed: a finite '//name//' > 0, got '//real_text(value))
    end subroutine positive

    subroutine non_negative(group, name, value)
      character(len=*), intent(in) :: group, name
      real(dp), intent(in) :: value
      if (status /= status_ok) return
      if (.not. (value >= 0.0_dp .and. ieee_is_finite(value))) call fail(group, name, &
          'allowed: a finite '//name//' >= 0, got '//real_text(value))
    end subroutine non_negative

    subroutine within(group, name, value, low, high, allowed)
      character(len=*), intent(in) :: group, name, allowed
      real(dp), intent(in) :: value, low, high
      if (status /= status_ok) return
      if (.not. (value >= low .and. value <= high)) call fail(group, name, &
          'allowed: '//allowed//', got '//real_text(value))
    end subroutine within

    subroutine one_of(group, name, value, choices)
      character(len=*), intent(in) :: group, name, value
      character(len=*), intent(in) :: choices(:)
      integer :: c
      character(len=:), allocatable :: listed
      if (status /= status_ok) return
      if (any(choices == value)) return
      listed = ''
      do c = 1, size(choices)
        listed = listed//merge(', ', '  ', c > 1)//"'"//trim(choices(c))//"'"
      end do
      status = status_bad_value
      message = trim(case%path)//': &'//group//': '//name//" = '"//snippet(trim(value), 1)// &
                "' is not allowed; choose one of "//listed(3:)
    end subroutine one_of

  end subroutine check_case

  !> Delta_w of Eq. 9, (rho_w - rho_o) / rho_w.
  pure real(dp) function reduced_gravity_fraction(case)
    type(case_config), intent(in) :: case
    reduced_gravity_fraction = (case%fluid%water_density - case%fluid%oil_density) &
                               / case%fluid%water_density
  end function reduced_gravity_fraction

  !> Gravity acting on the oil: g, or g Delta_w for the buoyancy-reduced model.
  pure real(dp) function effective_gravity(case)
    type(case_config), intent(in) :: case
    effective_gravity = case%fluid%gravity
    if (case%fluid%gravity_model == 'reduced') &
      effective_gravity = case%fluid%gravity * reduced_gravity_fraction(case)
  end function effective_gravity

  !> t_f of Eq. 10, (h0 / (g Delta_w))**(1/2), in s.
  pure real(dp) function collapse_time(case)
    type(case_config), intent(in) :: case
    collapse_time = sqrt(case%scene%column_height &
                         / (case%fluid%gravity * reduced_gravity_fraction(case)))
  end function collapse_time

  !> Fay's gravity-inertial diameter (Eq. 8 of the paper, k1 = 1.14) at time t, in m, for
  !> the cylinder whose longitudinal section is the column: V = pi/4 w**2 h0.
  pure real(dp) function fay_diameter(case, t)
    type(case_config), intent(in) :: case
    real(dp), intent(in) :: t
    real(dp), parameter :: k1 = 1.14_dp
    real(dp) :: volume
    volume = 0.25_dp * pi * case%scene%column_width**2 * case%scene%column_height
    fay_diameter = 2.0_dp * k1 * (max(reduced_gravity_fraction(case), 0.0_dp) &
                                  * case%fluid%gravity * volume * t**2)**0.25_dp
  end function fay_diameter

  subroutine to_namelist(case)
    type(case_config), intent(in) :: case
    associate (s => case%scene)
      tank_length = s%tank_length; tank_height = s%tank_height; plane_level = s%plane_level
      column_width = s%column_width; column_height = s%column_height
      column_centre = s%column_centre; spread_centre = s%spread_centre
      particle_spacing = s%particle_spacing; water = s%water
    end associate
    associate (f => case%fluid)
      oil = f%oil; oil_density = f%oil_density; oil_viscosity = f%oil_viscosity
      water_density = f%water_density; water_viscosity = f%water_viscosity
      gravity = f%gravity; gravity_model = f%gravity_model
    end associate
    associate (p => case%sph)
      kernel = p%kernel; smoothing_ratio = p%smoothing_ratio; eos_b = p%eos_b
      eos_gamma = p%eos_gamma; av_alpha = p%av_alpha; av_beta = p%av_beta
      av_epsilon = p%av_epsilon; renormalise_every = p%renormalise_every
      pressure_gradient = p%pressure_gradient; cspm_moment_floor = p%cspm_moment_floor
      variable_smoothing = p%variable_smoothing; laminar_viscosity = p%laminar_viscosity
      initial_pressure = p%initial_pressure; neighbour_skin = p%neighbour_skin
    end associate
    associate (t => case%time)
      time_step = t%time_step; end_time = t%end_time; integrator = t%integrator
      cfl_number = t%cfl_number
    end associate
    associate (b => case%boundary)
      restitution = b%restitution; particle_radius = b%particle_radius
      plane_count = b%plane_count; plane_x = b%plane_x; plane_y = b%plane_y
      plane_normal_x = b%plane_normal_x; plane_normal_y = b%plane_normal_y
    end associate
    associate (o => case%output)
      run_name = o%run_name; output_root = o%output_root; series_every = o%series_every
      snapshot_every = o%snapshot_every; progress = o%progress
      checkpoint_every = o%checkpoint_every
    end associate
    associate (c => case%checks)
      density_tolerance = c%density_tolerance; courant_limit = c%courant_limit
      min_neighbours = c%min_neighbours; max_neighbours = c%max_neighbours
      min_spacing_ratio = c%min_spacing_ratio; check_every = c%check_every
    end associate
  end subroutine to_namelist

  subroutine from_namelist(case)
    type(case_config), intent(inout) :: case
    associate (s => case%scene)
      s%tank_length = tank_length; s%tank_height = tank_height; s%plane_level = plane_level
      s%column_width = column_width; s%column_height = column_height
      s%column_centre = column_centre; s%spread_centre = spread_centre
      s%particle_spacing = particle_spacing; s%water = lower(water)
    end associate
    associate (f => case%fluid)
      f%oil = lower(oil); f%oil_density = oil_density; f%oil_viscosity = oil_viscosity
      f%water_density = water_density; f%water_viscosity = water_viscosity
      f%gravity = gravity; f%gravity_model = lower(gravity_model)
    end associate
    associate (p => case%sph)
      p%kernel = lower(kernel); p%smoothing_ratio = smoothing_ratio; p%eos_b = eos_b
      p%eos_gamma = eos_gamma; p%av_alpha = av_alpha; p%av_beta = av_beta
      p%av_epsilon = av_epsilon; p%renormalise_every = renormalise_every
      p%pressure_gradient = lower(pressure_gradient)
      p%cspm_moment_floor = cspm_moment_floor
      p%variable_smoothing = variable_smoothing; p%laminar_viscosity = laminar_viscosity
      p%initial_pressure = lower(initial_pressure); p%neighbour_skin = neighbour_skin
    end associate
    associate (t => case%time)
      t%time_step = time_step; t%end_time = end_time; t%integrator = lower(integrator)
      t%cfl_number = cfl_number
    end associate
    associate (b => case%boundary)
      b%restitution = restitution; b%particle_radius = particle_radius
      b%plane_count = plane_count; b%plane_x = plane_x; b%plane_y = plane_y
      b%plane_normal_x = plane_normal_x; b%plane_normal_y = plane_normal_y
    end associate
    associate (o => case%output)
      o%run_name = run_name; o%output_root = output_root; o%series_every = series_every
      o%snapshot_every = snapshot_every; o%progress = progress
      o%checkpoint_every = checkpoint_every
    end associate
    associate (c => case%checks)
      c%density_tolerance = density_tolerance; c%courant_limit = courant_limit
      c%min_neighbours = min_neighbours; c%max_neighbours = max_neighbours
      c%min_spacing_ratio = min_spacing_ratio; c%check_every = check_every
    end associate
  end subroutine from_namelist

  !> File name without directories and without its last extension.
  pure function file_stem(path) result(stem)
    character(len=*), intent(in) :: path
    character(len=:), allocatable :: stem
    integer :: slash, dot
    slash = index(path, '/', back=.true.)
    stem = trim(path(slash + 1:))
    dot = index(stem, '.', back=.true.)
    if (dot > 1) stem = stem(1:dot - 1)
  end function file_stem

  pure function joined(names) result(text)
    character(len=*), intent(in) :: names(:)
    character(len=:), allocatable :: text
    integer :: k
    text = ''
    do k = 1, size(names)
      if (k > 1) text = text//', '
      text = text//trim(names(k))
    end do
  end function joined

  pure function real_text(value) result(text)
    real(dp), intent(in) :: value
    character(len=:), allocatable :: text
    character(len=32) :: buffer
    write (buffer, '(g0.6)') value
    text = trim(adjustl(buffer))
  end function real_text

end module slick_case
