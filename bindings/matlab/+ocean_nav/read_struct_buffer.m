function out = read_struct_buffer(ptr, count, names)
%OCEAN_NAV.READ_STRUCT_BUFFER Reads the first COUNT structs of a buffer made by
%ocean_nav.struct_buffer into a struct of column vectors, one per field in NAMES.
for j = 1:numel(names)
    out.(names{j}) = zeros(count, 1);
end
p = ptr;
for k = 1:count
    v = p.Value;
    for j = 1:numel(names)
        out.(names{j})(k) = double(v.(names{j}));
    end
    p = p + 1;
end
end
