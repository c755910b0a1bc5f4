function bytes = memory_limit(newBytes)
%OCEAN_NAV.MEMORY_LIMIT The memory one library call may plan to use (bytes; default 4 GiB).
%   bytes = ocean_nav.memory_limit() returns it; ocean_nav.memory_limit(newBytes) sets it
%   (at least 1 MiB) first. Requests past it fail with 'ocean_nav:TOO_LARGE' before allocating.
ocean_nav.load();
if nargin > 0
    status = calllib('ocean_nav', 'ocean_nav_set_memory_limit', uint64(newBytes));
    ocean_nav.check(status, 'ocean_nav_set_memory_limit');
end
out = libpointer('uint64Ptr', uint64(0));
status = calllib('ocean_nav', 'ocean_nav_memory_limit', out);
ocean_nav.check(status, 'ocean_nav_memory_limit');
bytes = out.Value;
end
