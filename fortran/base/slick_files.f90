!> File-system operations the Fortran standard lacks (directories, atomic rename,
!> removal), through the C library.
module slick_files
  use, intrinsic :: iso_c_binding, only: c_int, c_char, c_null_char, c_ptr, c_size_t, &
                                         c_associated
  use slick_kinds, only: message_length
  implicit none
  private
  public :: make_directories, replace_file, remove_file, remove_matching, absolute_path

  interface
    integer(c_int) function c_mkdir(path, mode) bind(c, name='mkdir')
      import :: c_int, c_char
      character(kind=c_char), intent(in) :: path(*)
      integer(c_int), value :: mode
    end function c_mkdir
    integer(c_int) function c_rename(old, new) bind(c, name='rename')
      import :: c_int, c_char
      character(kind=c_char), intent(in) :: old(*), new(*)
    end function c_rename
    integer(c_int) function c_remove(path) bind(c, name='remove')
      import :: c_int, c_char
      character(kind=c_char), intent(in) :: path(*)
    end function c_remove
    integer(c_int) function c_remove_matching(pattern) bind(c, name='slick_remove_matching')
      import :: c_int, c_char
      character(kind=c_char), intent(in) :: pattern(*)
    end function c_remove_matching
    type(c_ptr) function c_getcwd(buffer, size) bind(c, name='getcwd')
      import :: c_ptr, c_char, c_size_t
      character(kind=c_char), intent(out) :: buffer(*)
      integer(c_size_t), value :: size
    end function c_getcwd
  end interface

  integer(c_int), parameter :: directory_mode = int(o'755', c_int)

contains

  !> mkdir -p: create `path` and any missing parents; ok is false when it still is no
  !> directory afterwards.
  subroutine make_directories(path, ok)
    character(len=*), intent(in) :: path
    logical, intent(out) :: ok
    integer :: k
    integer(c_int) :: ignored
    do k = 2, len_trim(path)
      if (path(k:k) == '/') ignored = c_mkdir(path(1:k - 1)//c_null_char, directory_mode)
    end do
    ignored = c_mkdir(trim(path)//c_null_char, directory_mode)
    ok = is_directory(path)
  end subroutine make_directories

  !> Rename `from` onto `to` in one step, so readers see the old file or the whole new one.
  subroutine replace_file(from, to, ok)
    character(len=*), intent(in) :: from, to
    logical, intent(out) :: ok
    ok = c_rename(trim(from)//c_null_char, trim(to)//c_null_char) == 0
  end subroutine replace_file

  subroutine remove_file(path)
    character(len=*), intent(in) :: path
    integer(c_int) :: ignored
    ignored = c_remove(trim(path)//c_null_char)
  end subroutine remove_file

  !> Remove every file matching the shell pattern `pattern` (slick_files.c).
  subroutine remove_matching(pattern)
    character(len=*), intent(in) :: pattern
    integer(c_int) :: ignored
    ignored = c_remove_matching(trim(pattern)//c_null_char)
  end subroutine remove_matching

  !> `path` made absolute: a relative path is taken from the working directory.
  function absolute_path(path) result(absolute)
    character(len=*), intent(in) :: path
    character(len=:), allocatable :: absolute
    character(kind=c_char) :: buffer(4096)
    integer :: k
    absolute = trim(path)
    if (len(absolute) > 0) then
      if (absolute(1:1) == '/') return
    end if
    if (.not. c_associated(c_getcwd(buffer, int(size(buffer), c_size_t)))) return
    k = findloc(buffer, c_null_char, dim=1)
    if (k <= 1) return
    block
      character(len=k - 1) :: directory
      integer :: m
      do m = 1, k - 1
        directory(m:m) = buffer(m)
      end do
      absolute = directory//'/'//trim(path)
    end block
  end function absolute_path

  logical function is_directory(path)
    character(len=*), intent(in) :: path
    integer :: unit, ios
    character(len=message_length) :: io_message
    ! A directory is where a file can be created.
    open (newunit=unit, file=trim(path)//'/.slick_probe', status='replace', iostat=ios, &
          iomsg=io_message)
    is_directory = ios == 0
    if (ios == 0) close (unit, status='delete')
  end function is_directory

end module slick_files
