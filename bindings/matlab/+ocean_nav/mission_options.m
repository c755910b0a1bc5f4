function options = mission_options(varargin)
%OCEAN_NAV.MISSION_OPTIONS The default mission (100 m goal radius, default vehicle, 20 s steps,
%6000 s limit) with name-value overrides, e.g. ocean_nav.mission_options('start_x_m', 500,
%'start_y_m', 500, 'goal_x_m', 4500, 'goal_y_m', 4200).
ocean_nav.init();
options = ocean_nav.set_fields(ocean_nav_mex('mission_options_default'), varargin{:});
end
