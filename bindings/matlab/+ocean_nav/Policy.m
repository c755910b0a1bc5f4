classdef Policy < handle
    %OCEAN_NAV.POLICY A learned policy loaded from ONNX (an OceanNavPolicy handle), released when
    %the object is deleted or cleared. Immutable; agents made from it keep the model.
    %   policy = ocean_nav.Policy('models/policy.onnx');                     % ONNX Runtime
    %   policy = ocean_nav.Policy('models/policy.onnx', 'backend', 'builtin');
    %   policy = ocean_nav.Policy(path, 'runtime_library_path', '/path/to/libonnxruntime.so');
    %ONNX Runtime is otherwise found through ORT_DYLIB_PATH or the system's library path.

    properties (SetAccess = private)
        Handle      % the gateway's uint64 handle of the OceanNavPolicy
        Info        % patch_size, num_actions, history_length, vehicle_features, dt_s, speed_mps, ...
        TurnRates   % the K actions' turn rates (rad/s), K x 1
    end

    methods
        function obj = Policy(path, varargin)
            ocean_nav.init();
            options = ocean_nav_mex('policy_options_default');
            for k = 1:2:numel(varargin)
                if strcmpi(varargin{k}, 'backend') && (ischar(varargin{k + 1}) || isstring(varargin{k + 1}))
                    code = find(strcmpi(varargin{k + 1}, {'onnx_runtime', 'builtin'})) - 1;
                    if isempty(code)
                        error('ocean_nav:INVALID_ARGUMENT', 'backend is ''onnx_runtime'' or ''builtin''');
                    end
                    varargin{k + 1} = code;
                end
            end
            options = ocean_nav.set_fields(options, varargin{:});
            obj.Handle = ocean_nav_mex('policy_load', char(path), options);
            [obj.Info, obj.TurnRates] = ocean_nav_mex('policy_info', obj.Handle);
        end

        function [patch, vehicle] = observe(obj, field, state, goal, t_s, speed_mps)
            %OBSERVE One observation as this policy's agents build it (ocean_nav_policy_observe):
            %patch is 3 x P x P single (current east, current north, map; rows south to north),
            %vehicle the V entries of the contract's vehicle layout, for the vehicle at state
            %[x_m, y_m, heading_rad] heading for goal [x, y] at t_s; speed_mps 0 (the default)
            %is the policy's training speed. The network takes the last history_length of them.
            if nargin < 6
                speed_mps = 0;
            end
            p = double(obj.Info.patch_size);
            [flat, vehicle] = ocean_nav_mex('policy_observe', obj.Handle, field.Handle, state, speed_mps, goal, t_s);
            % C order (channel, row, column) -> MATLAB's column-major 3 x P x P.
            patch = permute(reshape(flat, [p, p, 3]), [3, 2, 1]);
        end

        function delete(obj)
            %DELETE Releases the policy (ocean_nav_policy_free).
            if ~isempty(obj.Handle)
                ocean_nav_mex('policy_free', obj.Handle);
            end
            obj.Handle = [];
        end
    end
end
