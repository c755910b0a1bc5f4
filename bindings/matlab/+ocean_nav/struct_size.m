function n = struct_size(typeName)
%OCEAN_NAV.STRUCT_SIZE The library's size (bytes) of the option or info struct TYPENAME, e.g.
%'OceanNavFieldInfo': the value its first field, struct_size, must hold. Option structs get it
%from their _default() function; info structs (outputs) are made with it before the call.
ocean_nav.load();
size = libpointer('uint32Ptr', uint32(0));
status = calllib('ocean_nav', 'ocean_nav_struct_size', typeName, size);
ocean_nav.check(status, 'ocean_nav_struct_size');
n = size.Value;
end
