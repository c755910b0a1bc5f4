function params = glider_params(varargin)
%OCEAN_NAV.GLIDER_PARAMS The default vehicle (1 m/s, 0.02 rad/s turn-rate limit, RK4) with
%name-value overrides, e.g. ocean_nav.glider_params('integrator', 1) for Euler.
ocean_nav.load();
out = libstruct('OceanNavGliderParams');
status = calllib('ocean_nav', 'ocean_nav_glider_params_default', out);
ocean_nav.check(status, 'ocean_nav_glider_params_default');
params = ocean_nav.set_fields(get(out), varargin{:});
end
