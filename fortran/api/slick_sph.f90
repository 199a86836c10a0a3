!> slick_sph [--resume | --overwrite] CASE.nml: run one case and write its run directory;
!> with --resume, go on from the checkpoint in the run directory; with --overwrite,
!> replace an unfinished run there.
!> The exit status is one of those of slick_status (README.md lists them).
program slick_sph
  use, intrinsic :: iso_fortran_env, only: output_unit, error_unit
  use slick_kinds, only: dp, message_length, path_length
  use slick_status, only: status_ok, status_usage
  use slick_case, only: case_config, read_case
  use slick_simulation, only: run_record, run_case
  use slick_files, only: absolute_path
  implicit none
  type(case_config) :: case
  type(run_record) :: record
  character(len=path_length) :: path
  character(len=message_length) :: message
  character(len=path_length) :: argument
  integer :: status, last, k
  logical :: resume, overwrite

  resume = .false.
  overwrite = .false.
  path = ''
  do k = 1, command_argument_count()
    call get_command_argument(k, argument)
    select case (trim(argument))
    case ('--help', '-h')
      write (output_unit, '(a)') 'usage: slick_sph [--resume | --overwrite] CASE.nml', '', &
        'Run the case file CASE.nml (Fortran namelists; README.md lists every group and', &
        'variable) and write its run directory, output_root/run_name (default runs/ and the', &
        'case file''s stem, relative to the working directory). With --resume, go on from', &
        'the checkpoint in the run directory. A run directory that holds an unfinished run', &
        '(interrupted, or stopped by a check) is not replaced unless --overwrite is given.', &
        'OMP_NUM_THREADS sets the threads.', &
        'Exit status 0 when the run finished; README.md tables the others.'
      stop
    case ('--resume')
      resume = .true.
    case ('--overwrite')
      overwrite = .true.
    case default
      if (argument(1:1) == '-') call usage('unknown option '//trim(argument))
      if (len_trim(path) > 0) call usage('one case file only, got '//trim(path)//' and '// &
                                         trim(argument))
      path = argument
    end select
  end do
  if (len_trim(path) == 0) call usage('no case file given')
  if (resume .and. overwrite) call usage('--resume goes on from a run, --overwrite '// &
                                         'replaces it: give one')

  call read_case(path, path, case, status, message)
  if (status == status_ok) call run_case(case, resume, overwrite, record, status, message)
  if (status /= status_ok) then
    write (error_unit, '(a)') 'slick_sph: error: '//trim(message)
    stop status, quiet=.true.
  end if

  last = size(record%series, 1)
  ! The same lines as pyslick's (python -m pyslick run), from the same numbers.
  write (output_unit, '(a)') 'slick_sph: finished '//trim(path)
  write (output_unit, '(a,i0,a,i0,a,i0,a)') '  particles          ', record%oil_particles, &
    ' oil, ', record%water_particles, ' water and walls (', record%moving_particles, ' moving)'
  write (output_unit, '(a,i0,a,es10.3,a)') '  steps              ', record%steps, ' of ', &
    record%time_step, ' s'
  write (output_unit, '(a,f10.4,a)') '  end time           ', record%series(last, 1), ' s'
  write (output_unit, '(a,f10.4,a,f0.3,a)') '  diameter (SPH)     ', record%series(last, 2), &
    ' m (', record%series(last, 2) / record%fay_final, ' x Fay)'
  write (output_unit, '(a,f10.4,a)') '  diameter (Fay)     ', record%fay_final, ' m ('// &
    trim(record%fay_law)//' law)'
  write (output_unit, '(a,f10.4,a)') '  extent             ', record%series(last, 5), ' m'
  write (output_unit, '(a,f10.3,a)') '  wall time          ', record%wall_time, ' s'
  write (output_unit, '(a,f10.3,a)') '  time loop          ', record%loop_time, ' s'
  write (output_unit, '(a,es10.3)') '  particle-steps/s   ', &
    record%moving_particles * real(record%steps - record%resumed_from_step, dp) &
    / max(record%loop_time, 1.0e-9_dp)
  write (output_unit, '(a)') '  results in         '//absolute_path(record%directory)
  if (len_trim(record%warning) > 0) write (output_unit, '(a)') '  warning            '// &
    trim(record%warning)

contains

  !> The command line was wrong: say how, and how it goes.
  subroutine usage(what)
    character(len=*), intent(in) :: what
    write (error_unit, '(a)') 'slick_sph: error: '//what//'; usage: slick_sph [--resume | '// &
      '--overwrite] CASE.nml   (a namelist case file, see README.md)'
    stop status_usage, quiet=.true.
  end subroutine usage

end program slick_sph
