function options = glider_params(varargin)
%OCEAN_NAV.GLIDER_PARAMS The default vehicle (1 m/s, 0.02 rad/s turn-rate limit, RK4) with
%name-value overrides, e.g. ocean_nav.glider_params('integrator', 1) for Euler.
ocean_nav.init();
options = ocean_nav.set_fields(ocean_nav_mex('glider_params_default'), varargin{:});
end
