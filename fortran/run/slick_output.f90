!> Files of a run directory. Each file is written under a temporary name and renamed when
!> complete, so an interrupted or failed run never leaves a file that looks finished.
module slick_output
  use slick_kinds, only: dp, dims, message_length, path_length
  use slick_status, only: status_ok, status_output_failed
  use slick_particles, only: particle_set, id_order, csv_header, csv_real_columns, csv_values, &
                             csv_integers, snapshot_vectors, snapshot_vector_names, &
                             snapshot_vector, snapshot_scalars, snapshot_scalar_names, &
                             snapshot_scalar, snapshot_scalar_is_integer
  use slick_files, only: replace_file, remove_file
  implicit none
  private
  public :: write_series, write_particles, write_snapshot, write_summary, summary_entry
  public :: partial_suffix, open_partial, finish

  character(len=*), parameter :: partial_suffix = '.part'
  !> The unit of a file that open_partial could not open (newunit numbers are negative
  !> and never -huge).
  integer, parameter :: closed_unit = -huge(1)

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

  !> particles.csv: the state of every particle, fixed ones flagged, with its phase; the
  !> columns are slick_particles' table's.
  subroutine write_particles(path, particles, status, message)
    character(len=*), intent(in) :: path
    type(particle_set), intent(in) :: particles
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, k, a, place(particles%count)
    character(len=message_length) :: io_message
    character(len=64) :: row_format

    ! In the order of the ids (the scene as built, then the particles made during the
    ! run), whatever order the solver keeps them in.
    place = id_order(particles, 1, particles%count)
    write (row_format, '(a,i0,a)') '(', csv_real_columns, '(es24.16e3,","),i1,*(",",i0,:))'
    call open_partial(path, unit, ios, io_message)
    if (ios == 0) write (unit, '(a)', iostat=ios, iomsg=io_message) csv_header()
    do k = 1, particles%count
      if (ios /= 0) exit
      a = place(k)
      write (unit, row_format, iostat=ios, iomsg=io_message) csv_values(particles, a), &
        merge(1, 0, a > particles%moving), csv_integers(particles, a)
    end do
    call finish(path, unit, ios, io_message, status, message)
  end subroutine write_particles

  !> Legacy VTK polydata of the moving particles, which ParaView opens as a time series;
  !> its fields are slick_particles' table's.
  subroutine write_snapshot(path, particles, time, status, message)
    character(len=*), intent(in) :: path
    type(particle_set), intent(in) :: particles
    real(dp), intent(in) :: time
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, k, f, n, place(particles%moving)
    character(len=message_length) :: io_message

    n = particles%moving
    ! Points in the order of their ids, so that each keeps its number in time.
    place = id_order(particles, 1, n)
    call open_partial(path, unit, ios, io_message)
    if (ios == 0) write (unit, '(a/a,es16.8,a/a/a/a,i0,a)', iostat=ios, iomsg=io_message) &
      '# vtk DataFile Version 3.0', 'pyslick moving particles at t = ', time, ' s', 'ASCII', &
      'DATASET POLYDATA', 'POINTS ', n, ' double'
    call vectors(points(place))
    if (ios == 0) write (unit, '(a,i0,1x,i0)', iostat=ios, iomsg=io_message) 'VERTICES ', n, 2 * n
    do k = 1, n
      if (ios /= 0) exit
      write (unit, '(a,i0)', iostat=ios, iomsg=io_message) '1 ', k - 1
    end do
    if (ios == 0) write (unit, '(a,i0)', iostat=ios, iomsg=io_message) 'POINT_DATA ', n
    do f = 1, snapshot_vectors
      if (ios == 0) write (unit, '(a)', iostat=ios, iomsg=io_message) &
        'VECTORS '//trim(snapshot_vector_names(f))//' double'
      call vectors(snapshot_vector(particles, f, place))
    end do
    do f = 1, snapshot_scalars
      if (ios == 0) write (unit, '(a/a)', iostat=ios, iomsg=io_message) 'SCALARS '// &
        trim(snapshot_scalar_names(f))//trim(merge(' int 1   ', ' double 1', &
        snapshot_scalar_is_integer(f))), 'LOOKUP_TABLE default'
      if (ios /= 0 .or. n == 0) cycle
      if (snapshot_scalar_is_integer(f)) then
        write (unit, '(i0)', iostat=ios, iomsg=io_message) nint(snapshot_scalar(particles, f, place))
      else
        write (unit, '(es24.16e3)', iostat=ios, iomsg=io_message) snapshot_scalar(particles, f, place)
      end if
    end do
    call finish(path, unit, ios, io_message, status, message)

  contains

    pure function points(place) result(values)
      integer, intent(in) :: place(:)
      real(dp) :: values(size(place), 3)
      values = 0.0_dp
      values(:, 1:dims) = real(particles%pos(place, :), dp)
    end function points

    subroutine vectors(values)
      real(dp), intent(in) :: values(:, :)
      integer :: m
      do m = 1, size(values, 1)
        if (ios /= 0) exit
        write (unit, '(3(1x,es24.16e3))', iostat=ios, iomsg=io_message) values(m, :)
      end do
    end subroutine vectors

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
    ! A failed open leaves newunit undefined: finish must not close whatever unit that
    ! number happens to be (standard error, once).
    if (ios /= 0) unit = closed_unit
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
      if (unit /= closed_unit) close (unit, status='delete', iostat=close_status)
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
