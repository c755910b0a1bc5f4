function s = set_fields(s, varargin)
%OCEAN_NAV.SET_FIELDS Sets name-value pairs on an options struct, refusing unknown names.
if mod(numel(varargin), 2) ~= 0
    error('ocean_nav:INVALID_ARGUMENT', 'options come as name-value pairs');
end
for k = 1:2:numel(varargin)
    name = char(varargin{k});
    if ~isfield(s, name) || strcmp(name, 'reserved')
        error('ocean_nav:INVALID_ARGUMENT', 'no option ''%s'' (options: %s)', name, strjoin(fieldnames(s)', ', '));
    end
    s.(name) = varargin{k + 1};
end
end
