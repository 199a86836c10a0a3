!> Splitting a namelist file into groups and `name = value` items.
!>
!> The compiler's own namelist reader stops at the first problem with a message that often
!> names the wrong token (gfortran reports `dx = abc` as "Cannot match namelist object name
!> abc"). Reading one item at a time lets the case reader name the group and the variable
!> that is wrong. Values themselves are still parsed by the compiler's namelist read.
module slick_namelist
  use slick_kinds, only: message_length
  use slick_status, only: status_ok, status_missing_file, status_bad_syntax
  implicit none
  private
  public :: namelist_item, namelist_group, read_text_file, parse_groups
  public :: lower, snippet, max_case_bytes, closest

  !> Largest case file read: a case is a few kB, so anything past this is no case file.
  integer, parameter :: max_case_bytes = 1048576

  !> One `name = value` assignment, as written in the file.
  type :: namelist_item
    character(len=:), allocatable :: name   !< lower case, without any subscript
    character(len=:), allocatable :: text   !< the whole assignment, `name = value`
  end type namelist_item

  type :: namelist_group
    character(len=:), allocatable :: name   !< lower case, without the ampersand
    type(namelist_item), allocatable :: items(:)
  end type namelist_group

  character(len=*), parameter :: name_chars = &
    'abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_'

contains

  !> The whole file as one string, records joined by new-line characters.
  subroutine read_text_file(path, text, status, message)
    character(len=*), intent(in) :: path
    character(len=:), allocatable, intent(out) :: text
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, file_size
    logical :: exists
    character(len=message_length) :: io_message

    status = status_ok
    message = ''
    inquire (file=path, exist=exists)
    if (.not. exists) then
      status = status_missing_file
      message = trim(path)//': no such case file'
      text = ''
      return
    end if
    open (newunit=unit, file=path, access='stream', form='unformatted', action='read', &
          status='old', iostat=ios, iomsg=io_message)
    if (ios == 0) inquire (unit=unit, size=file_size, iostat=ios, iomsg=io_message)
    if (ios == 0 .and. file_size > max_case_bytes) then
      close (unit)
      status = status_bad_syntax
      write (message, '(a,i0,a,i0,a)') trim(path)//': the file has ', file_size, &
        ' bytes; a case file has at most ', max_case_bytes, ' (is it a case file?)'
      text = ''
      return
    end if
    if (ios == 0) then
      allocate (character(len=max(file_size, 0)) :: text)
      if (file_size > 0) read (unit, iostat=ios, iomsg=io_message) text
      close (unit)
    end if
    if (ios /= 0) then
      status = status_missing_file
      message = trim(path)//': cannot read the case file: '//trim(io_message)
      if (.not. allocated(text)) text = ''
    end if
  end subroutine read_text_file

  !> Every `&group ... /` block of a namelist file, with its items split apart.
  subroutine parse_groups(path, text, groups, status, message)
    character(len=*), intent(in) :: path, text
    type(namelist_group), allocatable, intent(out) :: groups(:)
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=:), allocatable :: clean
    type(namelist_group), allocatable :: grown(:)
    integer :: pos, name_end, body_end, count

    status = status_ok
    message = ''
    clean = without_comments(text)
    allocate (groups(0))
    count = 0
    pos = 1
    do
      ! Text between groups is ignored by the standard; anything but blanks there is a
      ! typo worth reporting (a group whose '&' was lost, say).
      do while (pos <= len(clean))
        if (.not. is_blank(clean(pos:pos))) exit
        pos = pos + 1
      end do
      if (pos > len(clean)) exit
      ! An '&' with no name after it starts no group either.
      if (clean(pos:pos) /= '&' .or. .not. names_a_group(clean, pos)) then
        status = status_bad_syntax
        message = trim(path)//': text outside any namelist group near "'// &
                  snippet(clean, pos)//'" (groups look like &name ... /)'
        return
      end if
      name_end = pos
      do while (name_end < len(clean))
        if (index(name_chars, clean(name_end + 1:name_end + 1)) == 0) exit
        name_end = name_end + 1
      end do
      body_end = group_end(clean, name_end + 1)
      if (body_end == 0) then
        status = status_bad_syntax
        message = trim(path)//': group '//clean(pos:name_end)//' has no closing "/"'
        return
      end if
      count = count + 1
      allocate (grown(count))
      grown(1:count - 1) = groups
      call move_alloc(grown, groups)
      groups(count)%name = lower(clean(pos + 1:name_end))
      call split_items(path, groups(count)%name, clean(name_end + 1:body_end - 1), &
                       groups(count)%items, status, message)
      if (status /= status_ok) return
      pos = body_end + 1
    end do
  end subroutine parse_groups

  !> True when the '&' at text(pos:pos) is followed by a group's name.
  pure logical function names_a_group(text, pos)
    character(len=*), intent(in) :: text
    integer, intent(in) :: pos
    names_a_group = .false.
    if (pos < len(text)) names_a_group = index(name_chars, text(pos + 1:pos + 1)) > 0
  end function names_a_group

  subroutine split_items(path, group, body, items, status, message)
    character(len=*), intent(in) :: path, group, body
    type(namelist_item), allocatable, intent(out) :: items(:)
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: starts(len(body) + 1), name_ends(len(body) + 1)
    integer :: count, pos, k, first, last
    logical :: in_quote
    character :: quote

    status = status_ok
    message = ''
    count = 0
    in_quote = .false.
    quote = ' '
    do pos = 1, len(body)
      if (in_quote) then
        if (body(pos:pos) == quote) in_quote = .false.
      else if (body(pos:pos) == '"' .or. body(pos:pos) == "'") then
        in_quote = .true.
        quote = body(pos:pos)
      else if (body(pos:pos) == '=') then
        count = count + 1
        call name_before(body, pos, starts(count), name_ends(count))
        if (starts(count) == 0) then
          status = status_bad_syntax
          message = trim(path)//': &'//group//': "=" without a variable name near "'// &
                    snippet(body, max(1, pos - 10))//'"'
          return
        end if
      end if
    end do
    if (count > 0) then
      first = verify(body(1:starts(1) - 1), ' ,'//achar(9)//achar(10)//achar(13))
    else
      first = verify(body, ' ,'//achar(9)//achar(10)//achar(13))
    end if
    if (first /= 0) then
      status = status_bad_syntax
      message = trim(path)//': &'//group//': expected "name = value" near "'// &
                snippet(body, first)//'"'
      return
    end if
    starts(count + 1) = len(body) + 1
    allocate (items(count))
    do k = 1, count
      last = starts(k + 1) - 1
      items(k)%text = trim(body(starts(k):last))
      items(k)%name = lower(body(starts(k):name_ends(k)))
    end do
  end subroutine split_items

  !> Start and end of the variable name that stands before the '=' at `eq`, dropping any
  !> subscript; start is 0 when there is none.
  subroutine name_before(body, eq, start, name_end)
    character(len=*), intent(in) :: body
    integer, intent(in) :: eq
    integer, intent(out) :: start, name_end
    integer :: pos

    start = 0
    name_end = 0
    pos = eq - 1
    do while (pos >= 1)
      if (.not. is_blank(body(pos:pos))) exit
      pos = pos - 1
    end do
    if (pos < 1) return
    if (body(pos:pos) == ')') then
      do while (pos >= 1)
        if (body(pos:pos) == '(') exit
        pos = pos - 1
      end do
      pos = pos - 1
    end if
    name_end = pos
    do while (pos >= 1)
      if (index(name_chars, body(pos:pos)) == 0) exit
      pos = pos - 1
    end do
    if (pos == name_end) return
    start = pos + 1
  end subroutine name_before

  !> Position of the '/' that closes the group whose body starts at `from`, 0 if none.
  pure integer function group_end(text, from)
    character(len=*), intent(in) :: text
    integer, intent(in) :: from
    integer :: pos
    logical :: in_quote
    character :: quote

    group_end = 0
    in_quote = .false.
    quote = ' '
    do pos = from, len(text)
      if (in_quote) then
        if (text(pos:pos) == quote) in_quote = .false.
      else if (text(pos:pos) == '"' .or. text(pos:pos) == "'") then
        in_quote = .true.
        quote = text(pos:pos)
      else if (text(pos:pos) == '/') then
        group_end = pos
        return
      end if
    end do
  end function group_end

  !> The text with every `! comment` outside quotes blanked out.
  pure function without_comments(text) result(clean)
    character(len=*), intent(in) :: text
    character(len=len(text)) :: clean
    integer :: pos
    logical :: in_quote, in_comment
    character :: quote

    clean = text
    in_quote = .false.
    in_comment = .false.
    quote = ' '
    do pos = 1, len(text)
      if (in_comment) then
        if (text(pos:pos) == achar(10)) then
          in_comment = .false.
        else
          clean(pos:pos) = ' '
        end if
      else if (in_quote) then
        if (text(pos:pos) == quote) in_quote = .false.
      else if (text(pos:pos) == '"' .or. text(pos:pos) == "'") then
        in_quote = .true.
        quote = text(pos:pos)
      else if (text(pos:pos) == '!') then
        in_comment = .true.
        clean(pos:pos) = ' '
      end if
    end do
  end function without_comments

  pure logical function is_blank(c)
    character, intent(in) :: c
    is_blank = c == ' ' .or. c == achar(9) .or. c == achar(10) .or. c == achar(13)
  end function is_blank

  !> Up to 30 characters of `text` from `pos`, new lines shown as blanks.
  pure function snippet(text, pos) result(s)
    character(len=*), intent(in) :: text
    integer, intent(in) :: pos
    character(len=:), allocatable :: s
    integer :: k
    s = text(pos:min(len(text), pos + 29))
    do k = 1, len(s)
      if (is_blank(s(k:k))) s(k:k) = ' '
      ! Binary junk would garble the terminal the message is printed on.
      if (iachar(s(k:k)) < 32 .or. iachar(s(k:k)) > 126) s(k:k) = '?'
    end do
    s = trim(s)
    if (pos + 29 < len(text)) s = s//'...'
  end function snippet

  !> The name among `names` closest to `name` (fewest single-letter edits), when it is
  !> within two edits or one of them holds the other; '' otherwise: the "did you mean"
  !> of a misspelt variable.
  pure function closest(name, names) result(best)
    character(len=*), intent(in) :: name, names(:)
    character(len=:), allocatable :: best
    integer :: k, distance, fewest
    best = ''
    fewest = 3
    do k = 1, size(names)
      distance = edits(trim(name), trim(names(k)))
      if (distance < fewest .or. (best == '' .and. len_trim(name) >= 3 .and. &
          (index(trim(names(k)), trim(name)) > 0 .or. index(trim(name), trim(names(k))) > 0))) then
        fewest = min(distance, fewest)
        best = trim(names(k))
      end if
    end do
  end function closest

  !> Levenshtein distance between a and b.
  pure integer function edits(a, b)
    character(len=*), intent(in) :: a, b
    integer :: row(0:len(b)), previous, diagonal, i, j
    row = [(j, j = 0, len(b))]
    do i = 1, len(a)
      diagonal = row(0)
      row(0) = i
      do j = 1, len(b)
        previous = row(j)
        row(j) = min(row(j) + 1, row(j - 1) + 1, diagonal + merge(0, 1, a(i:i) == b(j:j)))
        diagonal = previous
      end do
    end do
    edits = row(len(b))
  end function edits

  !> The text with ASCII capitals made small.
  pure function lower(text) result(out)
    character(len=*), intent(in) :: text
    character(len=len(text)) :: out
    integer :: k, code
    out = text
    do k = 1, len(text)
      code = iachar(text(k:k))
      if (code >= iachar('A') .and. code <= iachar('Z')) out(k:k) = achar(code + 32)
    end do
  end function lower

end module slick_namelist
