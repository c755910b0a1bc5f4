function options = min_travel_time_options(varargin)
%OCEAN_NAV.MIN_TRAVEL_TIME_OPTIONS The default level-set options (no horizon but the field's data, CFL 0.5, path
%points every 10 s, ...) with name-value overrides, e.g. ('goal_radius_m', 100).
ocean_nav.load();
out = libstruct('OceanNavMinTravelTimeOptions');
status = calllib('ocean_nav', 'ocean_nav_min_travel_time_options_default', out);
ocean_nav.check(status, 'ocean_nav_min_travel_time_options_default');
options = ocean_nav.set_fields(get(out), varargin{:});
end
