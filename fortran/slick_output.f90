!> Files of a run directory. Each file is written under a temporary name and renamed when
!> complete, so an interrupted or failed run never leaves a file that looks finished.
module slick_output
  use slick_kinds, only: dp, wp, dims, message_length, path_length
  use slick_status, only: status_ok, status_output_failed
  use slick_particles, only: particle_set
  use slick_files, only: replace_file, remove_file
  implicit none
  private
  public :: write_series, write_particles, write_snapshot, write_summary, summary_entry
  public :: partial_suffix, open_partial, finish

  character(len=*), parameter :: partial_suffix = '.part'

  !> One `"key": value` line of the summary; value is already JSON text.
  type :: summary_entry
    character(len=64) :: key = ''
    character(len=path_length) :: value = ''
  end type summary_entry

contains

  !> series.csv: one row per stored step, one column per name.
  subroutine write_series(path, names, series, status, message)
    character(len=*), intent(in) :: path, names(:)
    real(dp), intent(in) :: series(:, :)
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, k, c
    character(len=message_length) :: io_message
    character(len=:), allocatable :: header

    header = trim(names(1))
    do c = 2, size(names)
      header = header//','//trim(names(c))
    end do
    call open_partial(path, unit, ios, io_message)
    if (ios == 0) write (unit, '(a)', iostat=ios, iomsg=io_message) header
    do k = 1, size(series, 1)
      if (ios /= 0) exit
      write (unit, '(*(es24.16e3,:,","))', iostat=ios, iomsg=io_message) series(k, :)
    end do
    call finish(path, unit, ios, io_message, status, message)
  end subroutine write_series

  !> particles.csv: the state of every particle, fixed ones flagged, with its phase.
  subroutine write_particles(path, particles, status, message)
    character(len=*), intent(in) :: path
    type(particle_set), intent(in) :: particles
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, k, a, place(particles%count)
    character(len=message_length) :: io_message

    ! In the order of the scene as built, whatever order the solver keeps them in.
    place(particles%id) = [(k, k = 1, particles%count)]
    call open_partial(path, unit, ios, io_message)
    if (ios == 0) write (unit, '(a)', iostat=ios, iomsg=io_message) &
      'x_m,y_m,vx_m_s,vy_m_s,density_kg_m3,pressure_pa,smoothing_length_m,mass_kg_m,fixed,phase'
    do k = 1, particles%count
      if (ios /= 0) exit
      a = place(k)
      write (unit, '(8(es24.16e3,","),i1,",",i0)', iostat=ios, iomsg=io_message) &
        real(particles%pos(a, :), dp), real(particles%vel(a, :), dp), &
        real([particles%density(a), particles%pressure(a), particles%smoothing_length(a), &
              particles%mass(a)], dp), merge(1, 0, a > particles%moving), particles%phase(a)
    end do
    call finish(path, unit, ios, io_message, status, message)
  end subroutine write_particles

  !> Legacy VTK polydata of the moving particles, which ParaView opens as a time series.
  subroutine write_snapshot(path, particles, time, status, message)
    character(len=*), intent(in) :: path
    type(particle_set), intent(in) :: particles
    real(dp), intent(in) :: time
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, k, n, place(particles%moving), by_id(particles%count)
    character(len=message_length) :: io_message
    real(dp) :: point(3)

    n = particles%moving
    ! Points in the order of their ids (the scene as built, then the particles split
    ! from others in the order they were made), so that each keeps its number in time.
    by_id = 0
    by_id(particles%id(1:n)) = [(k, k = 1, n)]
    place = pack(by_id, by_id > 0)
    call open_partial(path, unit, ios, io_message)
    if (ios == 0) write (unit, '(a/a,es16.8,a/a/a/a,i0,a)', iostat=ios, iomsg=io_message) &
      '# vtk DataFile Version 3.0', 'pyslick moving particles at t = ', time, ' s', 'ASCII', &
      'DATASET POLYDATA', 'POINTS ', n, ' double'
    do k = 1, n
      if (ios /= 0) exit
      point = 0.0_dp
      point(1:dims) = real(particles%pos(place(k), :), dp)
      write (unit, '(3es24.16e3)', iostat=ios, iomsg=io_message) point
    end do
    if (ios == 0) write (unit, '(a,i0,1x,i0)', iostat=ios, iomsg=io_message) 'VERTICES ', n, 2 * n
    do k = 1, n
      if (ios /= 0) exit
      write (unit, '(a,i0)', iostat=ios, iomsg=io_message) '1 ', k - 1
    end do
    if (ios == 0) write (unit, '(a,i0/a)', iostat=ios, iomsg=io_message) &
      'POINT_DATA ', n, 'VECTORS velocity double'
    do k = 1, n
      if (ios /= 0) exit
      point = 0.0_dp
      point(1:dims) = real(particles%vel(place(k), :), dp)
      write (unit, '(3es24.16e3)', iostat=ios, iomsg=io_message) point
    end do
    call scalar_field('density', particles%density(place))
    call scalar_field('pressure', particles%pressure(place))
    call scalar_field('mass', particles%mass(place))
    if (ios == 0) write (unit, '(a/a)', iostat=ios, iomsg=io_message) &
      'SCALARS phase int 1', 'LOOKUP_TABLE default'
    do k = 1, n
      if (ios /= 0) exit
      write (unit, '(i0)', iostat=ios, iomsg=io_message) particles%phase(place(k))
    end do
    call finish(path, unit, ios, io_message, status, message)

  contains

    subroutine scalar_field(name, values)
      character(len=*), intent(in) :: name
      real(wp), intent(in) :: values(:)
      integer :: m
      if (ios == 0) write (unit, '(a/a)', iostat=ios, iomsg=io_message) &
        'SCALARS '//name//' double 1', 'LOOKUP_TABLE default'
      do m = 1, size(values)
        if (ios /= 0) exit
        write (unit, '(es24.16e3)', iostat=ios, iomsg=io_message) real(values(m), dp)
      end do
    end subroutine scalar_field

  end subroutine write_snapshot

  !> summary.json: a flat JSON object, written last so its presence marks a finished run.
  subroutine write_summary(path, entries, status, message)
    character(len=*), intent(in) :: path
    type(summary_entry), intent(in) :: entries(:)
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, k
    character(len=message_length) :: io_message

    call open_partial(path, unit, ios, io_message)
    if (ios == 0) write (unit, '(a)', iostat=ios, iomsg=io_message) '{'
    do k = 1, size(entries)
      if (ios /= 0) exit
      write (unit, '(a)', iostat=ios, iomsg=io_message) '  "'//trim(entries(k)%key)//'": '// &
        trim(entries(k)%value)//merge(',', ' ', k < size(entries))
    end do
    if (ios == 0) write (unit, '(a)', iostat=ios, iomsg=io_message) '}'
    call finish(path, unit, ios, io_message, status, message)
  end subroutine write_summary

  !> Open the temporary file of `path` for writing: formatted text, or with `binary`
  !> unformatted stream.
  subroutine open_partial(path, unit, ios, io_message, binary)
    character(len=*), intent(in) :: path
    integer, intent(out) :: unit, ios
    character(len=*), intent(out) :: io_message
    logical, intent(in), optional :: binary
    logical :: stream
    stream = .false.
    if (present(binary)) stream = binary
    if (stream) then
      open (newunit=unit, file=trim(path)//partial_suffix, access='stream', &
            form='unformatted', status='replace', action='write', iostat=ios, iomsg=io_message)
    else
      open (newunit=unit, file=trim(path)//partial_suffix, status='replace', action='write', &
            iostat=ios, iomsg=io_message)
    end if
  end subroutine open_partial

  !> Close the temporary file and give it its final name, or delete it on error.
  subroutine finish(path, unit, ios, io_message, status, message)
    character(len=*), intent(in) :: path
    integer, intent(in) :: unit, ios
    character(len=*), intent(in) :: io_message
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    logical :: renamed
    integer :: close_status

    status = status_ok
    message = ''
    if (ios /= 0) then
      close (unit, status='delete', iostat=close_status)
      call remove_file(trim(path)//partial_suffix)
      status = status_output_failed
      message = trim(path)//': cannot write: '//trim(io_message)
      return
    end if
    close (unit, iostat=close_status)
    call replace_file(trim(path)//partial_suffix, path, renamed)
    if (close_status /= 0 .or. .not. renamed) then
      call remove_file(trim(path)//partial_suffix)
      status = status_output_failed
      message = trim(path)//': cannot write the file (is another run writing the same '// &
                'run directory?)'
    end if
  end subroutine finish

end module slick_output
