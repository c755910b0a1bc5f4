function bytes = memory_limit(newBytes)
%OCEAN_NAV.MEMORY_LIMIT The memory one library call may plan to use (bytes, uint64; default 4 GiB).
%   bytes = ocean_nav.memory_limit() returns it; ocean_nav.memory_limit(newBytes) sets it
%   (process-wide, at least 1 MiB) first (ocean_nav_set_memory_limit). Requests past it fail
%   with 'ocean_nav:TOO_LARGE' before allocating.
ocean_nav.init();
if nargin > 0
    ocean_nav_mex('set_memory_limit', newBytes);
end
bytes = ocean_nav_mex('memory_limit');
end
