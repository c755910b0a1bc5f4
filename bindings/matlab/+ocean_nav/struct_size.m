function [n, gateway] = struct_size(typeName)
%OCEAN_NAV.STRUCT_SIZE The library's size (bytes, uint32) of the option or info struct
%TYPENAME, e.g. 'OceanNavFieldInfo' (ocean_nav_struct_size): the value its first field,
%struct_size, holds. GATEWAY is the size the MEX gateway was compiled with (0 for a struct it
%does not describe); they differ when the gateway was built against another ocean_nav.h.
ocean_nav.init();
[n, gateway] = ocean_nav_mex('struct_size', char(typeName));
end
