function options = forecast_options(kind, varargin)
%OCEAN_NAV.FORECAST_OPTIONS The default forecast options (ocean_nav_forecast_options_default)
%for KIND ('persistence', 'lag', 'smoothed', 'eddies' or the OceanNavForecastKind code) with
%name-value overrides, e.g.
%   o = ocean_nav.forecast_options('eddies', 'eddy_amplitude_mps', 0.2, 'seed', 7);
ocean_nav.init();
if nargin < 1
    kind = 'persistence';
end
if ischar(kind) || isstring(kind)
    code = find(strcmpi(char(kind), {'persistence', 'lag', 'smoothed', 'eddies'})) - 1;
    if isempty(code)
        error('ocean_nav:INVALID_ARGUMENT', 'forecast kind is ''persistence'', ''lag'', ''smoothed'' or ''eddies''');
    end
else
    code = kind;
end
options = ocean_nav.set_fields(ocean_nav_mex('forecast_options_default'), varargin{:});
options.kind = int32(code);
end
