function ptr = struct_buffer(typeName, template, count)
%OCEAN_NAV.STRUCT_BUFFER A caller-provided buffer of COUNT structs of C type TYPENAME (a
%libpointer to a struct array initialised from TEMPLATE), for functions that fill arrays.
ptr = libpointer([typeName 'Ptr'], repmat(template, 1, max(count, 1)));
end
