function options = analytic_options(kind, varargin)
%OCEAN_NAV.ANALYTIC_OPTIONS Default options of an analytic current pattern, with overrides.
%   options = ocean_nav.analytic_options('vortex', 'peak_speed_mps', 0.6)
%   KIND is 'uniform', 'double_gyre', 'vortex', 'meander', 'spin', 'centripetal' or its code
%   (OceanNavPatternKind). Defaults: 5 km square, 100 m cells, 0.5 m/s peak, 1 km scale, 2 h period.
ocean_nav.init();
kinds = {'uniform', 'double_gyre', 'vortex', 'meander', 'spin', 'centripetal'};
if ischar(kind) || isstring(kind)
    code = find(strcmpi(strrep(char(kind), '-', '_'), kinds)) - 1;
    if isempty(code)
        error('ocean_nav:INVALID_ARGUMENT', 'unknown pattern ''%s'' (one of %s)', kind, strjoin(kinds, ', '));
    end
else
    code = kind;
end
options = ocean_nav.set_fields(ocean_nav_mex('analytic_options_default', code), varargin{:});
end
