function options = min_travel_time_options(varargin)
%OCEAN_NAV.MIN_TRAVEL_TIME_OPTIONS The default level-set options (no horizon but the field's data, CFL 0.5, path
%points every 10 s, ...) with name-value overrides, e.g. ('goal_radius_m', 100).
ocean_nav.init();
options = ocean_nav.set_fields(ocean_nav_mex('min_travel_time_options_default'), varargin{:});
end
