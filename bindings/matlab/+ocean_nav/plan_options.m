function options = plan_options(varargin)
%OCEAN_NAV.PLAN_OPTIONS The default iLQR plan options (default vehicle, 20 s steps over 300 steps,
%100 m goal radius, goal-relative cost, ...) with name-value overrides, e.g.
%   ocean_nav.plan_options('horizon_steps', 150)
ocean_nav.init();
options = ocean_nav.set_fields(ocean_nav_mex('plan_options_default'), varargin{:});
end
