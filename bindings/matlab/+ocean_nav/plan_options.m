function options = plan_options(varargin)
%OCEAN_NAV.PLAN_OPTIONS The default iLQR plan options (default vehicle, 20 s steps over 300
%steps, 100 m goal radius, goal-relative cost, cold solves seeded with the time-optimal path
%(initial_guess = 1; 0 = the paper's plain initialisation), ...) with name-value overrides, e.g.
%   options = ocean_nav.plan_options('horizon_steps', uint32(150));
%   options = ocean_nav.plan_options('initial_guess', int32(0));
ocean_nav.load();
out = libstruct('OceanNavPlanOptions');
status = calllib('ocean_nav', 'ocean_nav_plan_options_default', out);
ocean_nav.check(status, 'ocean_nav_plan_options_default');
options = ocean_nav.set_fields(get(out), varargin{:});
end
