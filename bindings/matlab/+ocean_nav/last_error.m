function message = last_error()
%OCEAN_NAV.LAST_ERROR The calling thread's last error message (ocean_nav_last_error).
ocean_nav.load();
needed = libpointer('uint64Ptr', uint64(0));
calllib('ocean_nav', 'ocean_nav_last_error', [], uint64(0), needed);   % asks for the size
n = double(needed.Value);
if n <= 1
    message = '';
    return
end
[status, message] = calllib('ocean_nav', 'ocean_nav_last_error', blanks(n), uint64(n), needed);
if status ~= 0
    message = '';
end
end
